#version 330 core
// The monitor: the log image (less the mask for DSA), edge enhancement (unsharp mask over 3x3),
// window and level (attenuation dark), and the stored roadmap's vessels overlaid light.
uniform sampler2D u_log;
uniform sampler2D u_mask;
uniform sampler2D u_road;   // G: the iodine line integral when the roadmap was stored
uniform int u_dsa;
uniform int u_roadmap;
uniform float u_level, u_window, u_edge, u_road_gain;
out vec4 o_grey;

float V(ivec2 p, ivec2 hi) {
  p = clamp(p, ivec2(0), hi);
  float v = texelFetch(u_log, p, 0).r;
  if (u_dsa != 0) v -= texelFetch(u_mask, p, 0).r;
  return v;
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy), hi = textureSize(u_log, 0) - 1;
  float c = V(p, hi), sum = 0.0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) sum += V(p + ivec2(dx, dy), hi);
  float e = c + u_edge * (c - sum / 9.0);
  float g = clamp(0.5 - (e - u_level) / u_window, 0.0, 1.0);
  if (u_roadmap != 0) g += (1.0 - g) * clamp(texelFetch(u_road, p, 0).g * u_road_gain, 0.0, 0.7);
  o_grey = vec4(g, g, g, 1.0);
}
