/* The OpenCL kernel a user would write first for this model: one sample per work-item, a loop
 * over the lights, float3 arithmetic with normalize and pow. The benchmark runs it as the
 * baseline for clshade's kernels; keep it obvious rather than fast.
 * naive_light must match struct NaiveLight in peers/naive_kernel.cpp. */
typedef struct {
  float4 position;    /* xyz */
  float4 direction;   /* xyz: towards the light (directional) or the cone axis (spot) */
  float4 color;       /* rgb */
  float4 ambient;     /* rgb */
  float4 attenuation; /* constant, linear, quadratic, cos(cutoff) */
  float exponent;     /* spot falloff */
  uint type;          /* 0 directional, 1 point, 2 spot */
  uint has_cone;
  uint pad;
} naive_light;

__kernel void shade_naive(__global const float* px, __global const float* py,
                          __global const float* pz, __global const float* nx,
                          __global const float* ny, __global const float* nz, const uint count,
                          const uint light_count, __global const naive_light* lights,
                          const float4 eye, const float4 global_ambient, const float4 ka,
                          const float4 kd, const float4 ks, const float4 ke, const float shininess,
                          const uint blinn, __global float* rgb) {
  const size_t i = get_global_id(0);
  if (i >= count) return;
  const float3 v = (float3)(px[i], py[i], pz[i]);
  const float3 n = normalize((float3)(nx[i], ny[i], nz[i]));
  const float3 e = normalize(eye.xyz - v);

  float3 amb = (float3)(0.0f), dif = (float3)(0.0f), spe = (float3)(0.0f);
  for (uint k = 0; k < light_count; ++k) {
    const naive_light light = lights[k];
    float3 L;
    float att = 1.0f;
    if (light.type == 0) {
      L = light.direction.xyz;
    } else {
      const float3 w = light.position.xyz - v;
      const float d = length(w);
      L = normalize(w);
      att = 1.0f / (light.attenuation.x + light.attenuation.y * d + light.attenuation.z * d * d);
      if (light.has_cone) {
        const float cs = dot(-L, light.direction.xyz);
        att *= cs > light.attenuation.w ? pow(cs, light.exponent) : 0.0f;
      }
    }
    amb += att * light.ambient.xyz;
    const float n_dot_l = dot(n, L);
    if (n_dot_l > 0.0f) {
      float x;
      if (blinn) {
        x = dot(n, normalize(L + e));
      } else {
        x = dot(2.0f * n_dot_l * n - L, e);
      }
      const float s = pow(clamp(x, 0.0f, 1.0f), shininess);
      dif += att * n_dot_l * light.color.xyz;
      spe += att * s * light.color.xyz;
    }
  }
  const float3 c = ke.xyz + ka.xyz * (global_ambient.xyz + amb) + kd.xyz * dif + ks.xyz * spe;
  vstore3(c, i, rgb);
}
