#version 330 core
// The monitor: the log image (less the mask for DSA, built with DSA defined), edge enhancement
// (unsharp mask over the centre and its four neighbours), window and level (attenuation dark),
// and the stored roadmap's vessels overlaid light. At the detector readout's size.
uniform sampler2D u_log;
uniform sampler2D u_mask;
uniform sampler2D u_road;   // R: the iodine line integral when the roadmap was stored
uniform int u_roadmap;
uniform float u_level, u_window, u_edge, u_road_gain;
out vec4 o_grey;

float V(ivec2 p, ivec2 hi) {
  p = clamp(p, ivec2(0), hi);
#ifdef DSA
  return texelFetch(u_log, p, 0).r - texelFetch(u_mask, p, 0).r;
#else
  return texelFetch(u_log, p, 0).r;
#endif
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy), hi = textureSize(u_log, 0) - 1;
  float c = V(p, hi);
  float blur = 0.2 * (c + V(p + ivec2(1, 0), hi) + V(p - ivec2(1, 0), hi) + V(p + ivec2(0, 1), hi) + V(p - ivec2(0, 1), hi));
  float e = c + u_edge * (c - blur);
#ifdef DSA
  // the subtracted image shown as the iodine's own transmission, exp(-e), from the background's
  // grey: the same slope as the linear window for faint vessels, but overlapping ones (an ECA
  // origin over the ICA bulb) stay grey instead of clipping to a black blob
  float g0 = max(0.5 + u_level / u_window, 0.05);
  float g = clamp(g0 * exp(-e / (g0 * u_window)), 0.0, 1.0);
#else
  float g = clamp(0.5 - (e - u_level) / u_window, 0.0, 1.0);
#endif
  if (u_roadmap != 0) g += (1.0 - g) * clamp(texelFetch(u_road, p, 0).r * u_road_gain, 0.0, 0.7);
  o_grey = vec4(g, g, g, 1.0);
}
