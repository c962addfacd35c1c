// Cube-map faces in OpenGL's convention, shared by the shadow maps of point lights
// (shading/shadow.glsl) and the prefiltered environment (shading/environment.glsl). Same
// dialect as brdf.glsl (rules at its top).

// (sc, tc, ma) of direction d for cube face `face` (0..5 = +x -x +y -y +z -z), the OpenGL
// 3.3 specification's Table 3.21; the face coordinates are s = (sc/ma + 1)/2, t = (tc/ma + 1)/2.
// Linear in d, so scene/shadow_setup.cpp builds each face's render matrix from it.
SL_INLINE vec3 cubeFaceAxes(int face, vec3 d) {
  if (face == 0) return vec3(-d.z, -d.y, d.x);
  if (face == 1) return vec3(d.z, -d.y, -d.x);
  if (face == 2) return vec3(d.x, d.z, d.y);
  if (face == 3) return vec3(d.x, -d.z, -d.y);
  if (face == 4) return vec3(d.x, -d.y, d.z);
  return vec3(-d.x, -d.y, -d.z);
}

// The face whose major axis is d's largest component (ties: x before y before z).
SL_INLINE int cubeFaceOf(vec3 d) {
  vec3 a = abs(d);
  if (a.x >= a.y && a.x >= a.z) return d.x >= 0.0f ? 0 : 1;
  if (a.y >= a.z) return d.y >= 0.0f ? 2 : 3;
  return d.z >= 0.0f ? 4 : 5;
}
