#version 330 core
// A tube piece's bounding box (instanced unit cube), for the ray-cylinder chord in xray_tube.frag.
// Tubes thinner than a pixel are widened to 0.7 px with their attenuation lowered by the area
// ratio, so a 0.36 mm wire keeps its integral darkness instead of aliasing to gaps.
layout(location = 0) in vec3 a_corner;  // [0,1]^3
layout(location = 1) in vec3 a_p0;
layout(location = 2) in vec3 a_p1;
layout(location = 3) in vec3 a_n0;
layout(location = 4) in vec3 a_n1;
layout(location = 5) in vec2 a_r;       // r_out, r_in (m)
layout(location = 6) in float a_mu;     // 1/m
uniform mat4 u_clip;      // patient (relative to u_origin) -> clip
uniform vec3 u_origin;    // isocentre (m)
uniform vec3 u_src;       // source relative to u_origin
uniform vec3 u_dir;       // beam direction
uniform float u_pix;      // pixel size at the detector (m)
uniform float u_sid;      // m
out vec3 v_pos;
flat out vec3 v_p0, v_p1, v_a, v_n0, v_n1;
flat out vec3 v_rmu;      // r_out, r_in, mu after widening
void main() {
  vec3 p0 = a_p0 - u_origin, p1 = a_p1 - u_origin;
  vec3 ax = p1 - p0;
  float len = max(length(ax), 1e-9);
  vec3 a = ax / len;
  float depth = max(dot(0.5 * (p0 + p1) - u_src, u_dir), 1e-3);
  float re = max(a_r.x, 0.7 * u_pix * depth / u_sid);
  float k = re / max(a_r.x, 1e-9);
  vec3 b = normalize(cross(a, abs(a.x) < 0.9 ? vec3(1, 0, 0) : vec3(0, 1, 0)));
  vec3 c = cross(a, b);
  vec3 pos = p0 + a * mix(-re, len + re, a_corner.x) + b * (re * (2.0 * a_corner.y - 1.0)) +
             c * (re * (2.0 * a_corner.z - 1.0));
  v_pos = pos;
  v_p0 = p0; v_p1 = p1; v_a = a; v_n0 = a_n0; v_n1 = a_n1;
  v_rmu = vec3(re, a_r.y * k, a_mu / (k * k));
  gl_Position = u_clip * vec4(pos, 1.0);
}
