// Cube-map faces in OpenGL's convention, shared by the shadow maps of point lights
// (shading/shadow.glsl) and the prefiltered environment (shading/environment.glsl). Same
// dialect as brdf.glsl (rules at its top).

// (sc, tc, ma) of direction d for cube face `face` (0..5 = +x -x +y -y +z -z), the OpenGL
// 3.3 specification's Table 3.21; the face coordinates are s = (sc/ma + 1)/2, t = (tc/ma + 1)/2.
// Linear in d, so scene/shadow_setup.cpp builds each face's render matrix from it. Written
// as selections per component rather than a return per face (the same values), so that the
// CPU backend's loops over many directions vectorize it (GCC if-converts no more than four
// ways into one value).
SL_INLINE vec3 cubeFaceAxes(int face, vec3 d) {
  //          +x   -x   +y   -y   +z   -z
  //   sc:    -z    z    x    x    x   -x
  //   tc:    -y   -y    z   -z   -y   -y
  //   ma:     x   -x    y   -y    z   -z
  float sc = face < 2 ? (face == 0 ? -d.z : d.z) : (face == 5 ? -d.x : d.x);
  float tc = face == 2 ? d.z : (face == 3 ? -d.z : -d.y);
  float major = face < 2 ? d.x : (face < 4 ? d.y : d.z);
  float ma = (face & 1) == 0 ? major : -major;
  return vec3(sc, tc, ma);
}

// The face whose major axis is d's largest component (ties: x before y before z), positive
// or negative by that component's sign; without branches, as cubeFaceAxes.
SL_INLINE int cubeFaceOf(vec3 d) {
  vec3 a = abs(d);
  bool isX = a.x >= a.y && a.x >= a.z;
  bool isY = !isX && a.y >= a.z;
  float major = isX ? d.x : (isY ? d.y : d.z);
  int axis = isX ? 0 : (isY ? 2 : 4);
  return axis + (major >= 0.0f ? 0 : 1);
}
