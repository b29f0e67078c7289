// GLSL 3.30 sources of the viewer's two programs.
#pragma once

namespace penumbra::shaders {

// The lit mesh. Radiance is linear and interpolated linearly across each element (the
// perspective-correct interpolation of a per-vertex value is exactly linear on the
// surface, as the mesh means it); exposure scales it, then it is clamped and encoded to
// sRGB here, so the 8-bit target holds display values, as `penumbra render --png` writes.
//
// Everything but the encoding is done per vertex, so that one vec3 is interpolated (on a
// software rasteriser the cost of an element grows with its varyings). Which side is seen
// is the same at every vertex of a face — the eye against the face's plane, as the offline
// renderer decides it from the ray and the geometric normal — so choosing front or back
// per vertex and interpolating equals interpolating both and choosing per fragment.
inline constexpr const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;     // relative to the scene's centre
layout(location = 1) in vec3 a_front;        // linear radiance, front side
layout(location = 2) in vec3 a_back;         // linear radiance, back side
layout(location = 3) in vec3 a_reflectance;
layout(location = 4) in uint a_face;
layout(location = 5) in vec4 a_plane;        // the face's plane: normal, offset (scene-centred)
layout(location = 6) in vec3 a_direct;       // linear radiance of the direct light, front side
uniform mat4 u_mvp;
uniform vec3 u_eye;         // scene-centred
uniform int u_shading;      // 0 lit, 1 direct, 2 reflectance, 3 flat (view_settings.hpp)
uniform float u_scale;      // 2^exposure, for lit and direct
out vec3 v_colour;          // linear, before the encoding

// Distinct colours for neighbouring ids: hues a golden-ratio step apart.
vec3 face_colour(uint f) {
  float h = fract(float(f) * 0.61803398875 + 0.13);
  vec3 k = clamp(abs(fract(vec3(h) + vec3(0.0, 2.0 / 3.0, 1.0 / 3.0)) * 6.0 - 3.0) - 1.0, 0.0, 1.0);
  return mix(vec3(1.0), k, 0.75) * 0.6;
}

void main() {
  gl_Position = u_mvp * vec4(a_position, 1.0);
  bool front = dot(a_plane.xyz, u_eye) > a_plane.w;
  if (u_shading <= 1) {
    // The back of a one-sided face is black, as in the offline renderer. (A double-sided
    // face's back gets direct light only: the radiosity mesh covers front sides.)
    v_colour = (front ? (u_shading == 0 ? a_front : a_direct) : a_back) * u_scale;
  } else {
    // Unlit modes: backs are dimmed so one sees which side faces the camera.
    v_colour = (u_shading == 2 ? a_reflectance : face_colour(a_face)) * (front ? 1.0 : 0.25);
  }
}
)";

inline constexpr const char* kMeshFragment = R"(#version 330 core
in vec3 v_colour;
out vec4 o_colour;

// IEC 61966-2-1, the same piecewise curve as renderer/src/image_io.cpp, except that the
// power 1.055 c^(1/2.4) − 0.055 is evaluated as a fit in c^(1/2), c^(1/4), c^(1/8), 1 and c
// (three square roots instead of pow's log2 and exp2, about half the cost of the encoding
// on llvmpipe): a minimax fit on [0.0031308, 1] whose error stays below 0.01/255, so a
// byte differs from the exact curve's only where that rounds the other way, by one.
vec3 srgb_encode(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  vec3 lo = 12.92 * c;
  vec3 s1 = sqrt(c), s2 = sqrt(s1), s3 = sqrt(s2);
  vec3 hi = 0.65396944 * s1 + 0.68876922 * s2 - 0.31852980 * s3 - 0.0040521975 - 0.020188371 * c;
  return mix(hi, lo, lessThanEqual(c, vec3(0.0031308)));
}

void main() { o_colour = vec4(srgb_encode(v_colour), 1.0); }
)";

// Overlay lines: display colours, drawn as they are (no light, no exposure, no encoding).
// Lines lie exactly on surfaces, so they would fight them in the depth test. Each vertex
// slides toward the eye by a fraction of its distance: along its own view ray, so it
// projects to the same pixel, but a few pixels' worth nearer (renderer_gl.cpp). Offsetting
// the surfaces instead (glPolygonOffset) scales with each face's slope, and at an edge
// where a steep and a flat face meet the flat one would then poke through the other.
inline constexpr const char* kLineVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_colour;
layout(location = 2) in float a_dash;   // distance along a dashed curve (scene units), < 0: solid
layout(location = 3) in float a_priority;   // 0-5: of coinciding lines the highest shows
uniform mat4 u_mvp;
uniform vec3 u_eye;            // in the same (scene-centred) coordinates as a_position
uniform float u_toward_eye;    // fraction of the distance to the eye
out vec3 v_colour;
out float v_dash;
void main() {
  gl_Position = u_mvp * vec4(mix(a_position, u_eye, u_toward_eye * (1.0 + 0.02 * a_priority)), 1.0);
  v_colour = a_colour;
  v_dash = a_dash;
}
)";

// Dashed lines (EEE curves) keep the first half of every dash period and drop the rest;
// the distance is interpolated perspective-correctly, i.e. linearly along the 3D segment.
inline constexpr const char* kLineFragment = R"(#version 330 core
in vec3 v_colour;
in float v_dash;
uniform float u_dash_period;   // scene units
out vec4 o_colour;
void main() {
  if (v_dash >= 0.0 && fract(v_dash / u_dash_period) >= 0.5) discard;
  o_colour = vec4(v_colour, 1.0);
}
)";

}  // namespace penumbra::shaders
