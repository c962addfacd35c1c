// The shading frame and view vector, shared by both backends like brdf.glsl (same dialect).

struct ShadingFrame {
  vec3 n;
  vec3 t;
  vec3 b;
};

// Face normal of a counter-clockwise triangle, thesis eq. 4-4 oriented outward:
// normalize((b - a) x (c - a)); (0, 1, 0) for a zero-area triangle (geometry's
// kFallbackNormal, what generateFaceNormals gives one), never NaN. The renderers' one face
// normal: flat shading's on both backends, and the CPU backend's geometric normal for phong's
// shadow lookup.
SL_INLINE vec3 triangleFaceNormal(vec3 a, vec3 b, vec3 c) {
  vec3 n = cross(b - a, c - a);
  float len = length(n);
  return len > 0.0f ? n / len : vec3(0.0f, 1.0f, 0.0f);
}

// Builds an orthonormal frame from a unit normal and an approximate tangent: Gram-Schmidt,
// bitangent cross(n, t) * sign(handedness), then the tangent rotated about n by the angle
// whose cosine and sine are given (a material's anisotropy_rotation). A tangent parallel to
// n (or zero) is replaced by a deterministic perpendicular.
SL_INLINE ShadingFrame makeShadingFrame(vec3 n, vec3 tangent, float handedness, float cosRot,
                                        float sinRot) {
  vec3 t = tangent - n * dot(n, tangent);
  float len = length(t);
  if (len < 1e-6f) {
    vec3 axis = abs(n.x) < 0.9f ? vec3(1.0f, 0.0f, 0.0f) : vec3(0.0f, 1.0f, 0.0f);
    t = normalize(cross(axis, n));
  } else {
    t = t / len;
  }
  vec3 b = cross(n, t) * (handedness < 0.0f ? -1.0f : 1.0f);
  ShadingFrame f;
  f.n = n;
  f.t = t * cosRot + b * sinRot;
  f.b = b * cosRot - t * sinRot;
  return f;
}

// V: toward the eye, or the constant direction toward an orthographic camera.
SL_INLINE vec3 viewVector(vec3 p, vec3 eye, vec3 towardCamera, bool orthographic) {
  return orthographic ? towardCamera : normalize(eye - p);
}
