// Incoming direct light from one spotlight (spec 5.3.5 eq. 5.3 without the BRDF): returns
// I * shape * V * cos(theta) / d^2 and the unit vector towards the light. Shared by the deferred
// pass and the voxelization (which stores diffuse emittance, spec 5.3.6.4).
vec3 incident_light(GpuLight light, vec3 p, vec3 n, int shadow_filter, float size_scale, out vec3 l) {
  bool distant = light.cone.w > 0.5;
  vec3 to_point;
  float falloff;
  l = vec3(0.0, 0.0, 1.0);
  if (distant) {
    to_point = light.direction_fov.xyz;
    falloff = 1.0;
  } else {
    vec3 d = p - light.position_radius.xyz;
    float dist2 = dot(d, d);
    if (!(dist2 > 1e-12)) return vec3(0.0);
    to_point = d * inversesqrt(dist2);
    // A sphere (or disk) light of radius r: I cos / (d^2 + r^2), as Cycles measures (exact on the
    // axis of a Lambertian disk; 1/d^2 far away).
    float r = light.position_radius.w;
    falloff = 1.0 / (dist2 + r * r);
    // A frustum lights exactly what it sees: the faces of a point light, an area light or a wide
    // spot (addon/export/light.py) tile the sphere of directions without overlap, each drawing
    // its own shadow map. A single spot's cone lies inside its square frustum.
    int face = int(light.clip.z);
    if (face != 0) {
      // A face of a cube (hemicube): it owns the directions whose dominant axis in the light's
      // shared frame is its own, ties to the lower axis. Every face computes the same q from the
      // same bits, so a direction on a seam (|q.x| = |q.y|) is lit by exactly one face; two
      // inclusive frustum tests lit it twice (a 2x diagonal on grid-aligned floors).
      vec3 q = vec3(dot(d, light.frame_x.xyz), dot(d, light.frame_y.xyz), dot(d, light.frame_z.xyz));
      vec3 a = abs(q);
      int dominant = (a.x >= a.y && a.x >= a.z) ? 0 : (a.y >= a.z ? 1 : 2);
      int k = abs(face) - 1;
      float along = k == 0 ? q.x : (k == 1 ? q.y : q.z);
      if (dominant != k || !(face > 0 ? along > 0.0 : along < 0.0)) return vec3(0.0);
    } else {
      vec4 c = light.view_proj * vec4(p, 1.0);
      if (c.w <= 0.0 || any(greaterThan(abs(c.xy), vec2(c.w)))) return vec3(0.0);
    }
  }
  l = -to_point;
  float n_dot_l = dot(n, l);
  if (n_dot_l <= 0.0) return vec3(0.0);
  // Cone and profile lie around the light's emission axis, which is the frustum's own only for a
  // single-frustum spot: the side faces of a wide spot share the spot's cone.
  float shape = spot_cone_falloff(to_point, light.profile_axis.xyz, light.cone.x, light.cone.y) *
                emission_profile(to_point, light.profile_axis.xyz, light.cone.z);
  if (shape <= 0.0) return vec3(0.0);
  float visibility = shadow_visibility(light, p, n, shadow_filter, size_scale);
  return light.intensity.rgb * (shape * falloff * visibility * n_dot_l);
}
