// Shadow-map lookup that replaces VTK's exponential test. It is a post-replacement of the
// head of VTK's calcShadow(): this text defines a calcShadow() with the same signature and
// ends by renaming VTK's own function, which stays in the source, unused.
//
// The baker stores exp(depthC * d) per texel, d = light-space depth in [0, 1], linear
// from the light camera's near to far plane; log(texel) / depthC decodes it exactly.
// Texels are read unfiltered (texelFetch): a depth compare per tap, then the taps are
// averaged (percentage-closer filtering). The wide kernels look up a few probe taps first
// and the rest only where the probes disagree (see "Early exits" below).
//
// Compile-time constants (the technique defines them in front of this text):
//   MLV_KERNEL       0: one tap, 1: 3x3, 2: 5x5, 3: rotated Poisson disk (32 taps)
//   MLV_PCSS         1: percentage-closer soft shadows (blocker search, variable PCF)
//   MLV_GATHER       1: the box kernels' spacing is 1 texel: their taps come from gathers
//                    of 2 x 2 texels (where the context has them, GL_ARB_texture_gather)
// They are not uniforms because a software rasterizer (llvmpipe) runs every side of a
// uniform branch: with a runtime kernel choice each fragment paid for all kernels and
// PCSS (one-tap shadows took 104 ms per 800x600 frame instead of 20 ms).
//
// Custom uniforms (declared by VTK):
//   mlvRadius        tap spacing (3x3, 5x5) or disk radius (Poisson), texels
//   mlvBiasConstant  constant bias, world units along the light's view axis
//   mlvBiasSlope     slope-scaled bias: multiples of the receiver's depth change per texel
//   mlvReceiverPlane 1: compare each tap with the receiver plane extended to that texel
//   mlvAspect        aspect ratio the baker rendered the light camera with (viewport w/h)
//   mlvLightRadius   area light radius, world units (PCSS)
//   mlvPcssMaxRadius largest blocker-search / filter radius, texels (PCSS)

// Poisson disks. The first four taps of each lie near the rim, about a quarter turn
// apart: with the centre they are the probes of the early exits below.
const vec2 mlvDisk16[16] = vec2[16](
  vec2(+0.9575, +0.1800), vec2(-0.3997, +0.7471), vec2(-0.9286, +0.0298), vec2(+0.2251, -0.9121),
  vec2(+0.2502, +0.7944), vec2(+0.5514, -0.5496), vec2(+0.5941, -0.0641), vec2(-0.3939, -0.4431),
  vec2(+0.0091, +0.1070), vec2(-0.0063, -0.5050), vec2(-0.6680, +0.3557), vec2(+0.7256, +0.5943),
  vec2(-0.7485, -0.6315), vec2(-0.4341, +0.0323), vec2(+0.4057, +0.2874), vec2(-0.0668, +0.5109));

const vec2 mlvDisk32[32] = vec2[32](
  vec2(-0.9312, -0.2204), vec2(+0.9673, -0.0804), vec2(-0.0937, +0.9371), vec2(-0.0513, -0.9699),
  vec2(+0.0073, -0.3239), vec2(+0.6536, -0.2381), vec2(+0.6895, +0.5705), vec2(-0.1054, +0.4258),
  vec2(+0.7207, +0.1591), vec2(+0.3553, +0.1672), vec2(-0.1587, -0.6330), vec2(-0.4147, -0.4142),
  vec2(-0.2949, -0.1052), vec2(-0.2567, +0.1629), vec2(+0.3711, -0.8534), vec2(+0.4131, +0.5410),
  vec2(-0.8751, +0.3658), vec2(-0.5077, +0.2867), vec2(-0.4874, -0.8650), vec2(-0.4607, +0.5849),
  vec2(+0.6337, -0.6782), vec2(+0.3878, -0.1579), vec2(-0.7356, -0.6315), vec2(+0.8560, -0.4432),
  vec2(+0.1002, +0.6932), vec2(+0.4616, -0.4426), vec2(+0.4775, +0.8451), vec2(-0.9886, +0.0434),
  vec2(-0.6150, -0.0609), vec2(+0.1521, -0.5799), vec2(-0.7436, +0.6023), vec2(-0.3598, +0.8542));

// The taps of the 3x3 and 5x5 boxes other than their corners and centre (the 5x5's probes).
const ivec2 mlvBox3[4] = ivec2[4](ivec2(0, -1), ivec2(-1, 0), ivec2(1, 0), ivec2(0, 1));
const ivec2 mlvBox5[20] = ivec2[20](
  ivec2(-1, -2), ivec2(0, -2), ivec2(1, -2), ivec2(-2, -1), ivec2(-1, -1), ivec2(0, -1), ivec2(1, -1),
  ivec2(2, -1), ivec2(-2, 0), ivec2(-1, 0), ivec2(1, 0), ivec2(2, 0), ivec2(-2, 1), ivec2(-1, 1),
  ivec2(0, 1), ivec2(1, 1), ivec2(2, 1), ivec2(-1, 2), ivec2(0, 2), ivec2(1, 2));

// The fragment seen from one light.
struct MlvLightPoint
{
  vec2 texel;           // continuous texel coordinates in the map
  float depth;          // light-space depth in [0, 1]
  vec2 slope;           // receiver plane: d depth / d texel
  float texelsPerWorld; // map texels per world unit across the light direction
  bool facing;          // the surface faces the light
};

MlvLightPoint mlvProject(vec4 vert, mat4 S, int parallel, float nearZ, float farZ, ivec2 size)
{
  MlvLightPoint lp;
  // Two tangents of the surface with cross(t1, t2) = normal: the projected winding of
  // (t1, t2) says whether the light camera sees the front of the surface (as culling
  // would), and their images give the receiver plane in the map.
  vec4 q = S * vert;
  vec4 a = S * vec4(mlvTangent1VC, 0.0);
  vec4 b = S * vec4(mlvTangent2VC, 0.0);
  vec2 uv = q.xy / q.w;
  vec2 dua = (a.xy * q.w - q.xy * a.w) / (q.w * q.w);
  vec2 dub = (b.xy * q.w - q.xy * b.w) / (q.w * q.w);
  // VTK's lookup matrix assumes aspect 1 but the baker drew with the viewport's aspect:
  // undo the horizontal squeeze so non-square viewports get correct shadows.
  vec2 squeeze = vec2(1.0 / mlvAspect, 1.0);
  uv.x = 0.5 + (uv.x - 0.5) / mlvAspect;
  lp.texel = uv * vec2(size);
  mat2 J = mat2(dua * squeeze * vec2(size), dub * squeeze * vec2(size));  // columns
  float dda = parallel == 1 ? a.z : a.w / (farZ - nearZ);
  float ddb = parallel == 1 ? b.z : b.w / (farZ - nearZ);
  lp.depth = parallel == 1 ? q.z : (q.w - nearZ) / (farZ - nearZ);
  float det = determinant(J);
  lp.facing = det > 0.0;
  // Largest singular value of J: texels per world unit where the surface is not
  // foreshortened, i.e. across the light direction.
  float fro = dot(J[0], J[0]) + dot(J[1], J[1]);
  lp.texelsPerWorld = sqrt(0.5 * (fro + sqrt(max(fro * fro - 4.0 * det * det, 0.0))));
  vec2 slope = abs(det) > 1e-12 * fro ? transpose(inverse(J)) * vec2(dda, ddb) : vec2(0.0);
  // Clamp at a grazing angle of about 85 degrees (tan = 11.4): steeper receivers would
  // get a bias so large that shadows detach.
  float maxSlope = 11.4 / (lp.texelsPerWorld * (farZ - nearZ));
  float len = length(slope);
  lp.slope = len > maxSlope ? slope * (maxSlope / len) : slope;
  return lp;
}

// Depth of the nearest surface in texel t, or 2.0 (beyond the far plane) if none.
float mlvOccluder(sampler2D map, ivec2 t, ivec2 size)
{
  bool inside = all(greaterThanEqual(t, ivec2(0))) && all(lessThan(t, size));
  float raw = inside ? texelFetch(map, clamp(t, ivec2(0), size - 1), 0).r : 0.0;
  // exp(depthC * d) >= 1 where geometry was drawn; the cleared background reads 0.
  return raw < 0.5 ? 2.0 : log(raw) / depthC;
}

// Receiver depth compared with texel t: the plane extended to the texel centre.
float mlvReceiver(MlvLightPoint lp, ivec2 t)
{
  return mlvReceiverPlane == 1 ? lp.depth + dot(lp.slope, vec2(t) + 0.5 - lp.texel) : lp.depth;
}

// 1.0 if the light reaches the point through the tap at offset off (texels).
float mlvTap(sampler2D map, ivec2 size, MlvLightPoint lp, vec2 off, float bias)
{
  ivec2 t = ivec2(floor(lp.texel + off));
  return mlvReceiver(lp, t) - bias <= mlvOccluder(map, t, size) ? 1.0 : 0.0;
}

// A per-pixel rotation of the Poisson disk (interleaved gradient noise): banding becomes
// fine noise.
mat2 mlvRotation()
{
  float angle = 6.2831853 * fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
  float c = cos(angle);
  float s = sin(angle);
  return mat2(c, s, -s, c);
}

// Early exits. llvmpipe shades a block of fragments as one SIMD group: it runs both sides
// of every branch (an if costs its body everywhere), but it skips a loop that no fragment
// of the group enters. So each kernel looks up a few probe taps (its corners or rim, and
// its centre) in straight code, and its other taps in a loop whose bound is 0 where the
// probes agree: wide lit or shadowed regions take the probes' answer, and only groups
// near a shadow's edge pay for the full kernel (the probes count among its taps where
// they are its taps). Measured on llvmpipe, one level of such loops pays; a loop nested
// in another (or a break at the probes inside one loop) costs more than it saves. A loop
// costs more than its body in straight code where it is entered: it pays only where most
// groups skip most of the work (the 5x5 box's 20 taps, the Poisson disk's 28). It did not
// for the 3x3 box's 4 other taps (straight code was 4% faster), nor around a whole shadow
// light's lookup (a multi-sample light's lights after probe lights: twice the cost of the
// straight code where entered, no gain overall).

// A (2h + 1)^2 box of taps with spacing radius, h = 1 (3x3: every tap) or 2 (5x5: probes first).
float mlvBox(sampler2D map, ivec2 size, MlvLightPoint lp, int h, float radius, float bias)
{
  float d = float(h) * radius;
  float probe = mlvTap(map, size, lp, vec2(-d, -d), bias) + mlvTap(map, size, lp, vec2(d, -d), bias)
              + mlvTap(map, size, lp, vec2(-d, d), bias) + mlvTap(map, size, lp, vec2(d, d), bias)
              + mlvTap(map, size, lp, vec2(0.0), bias);
  // The 3x3 box looks up its four other taps everywhere (a constant bound: straight code):
  // measured on llvmpipe, that is cheaper than the loop that could skip them.
  int rest = h == 1 ? 4 : (probe == 0.0 || probe == 5.0 ? 0 : 20);
  float sum = probe;
  for (int k = 0; k < rest; ++k)
  {
    sum += mlvTap(map, size, lp, vec2(h == 1 ? mlvBox3[k & 3] : mlvBox5[k]) * radius, bias);
  }
  return rest == 0 ? probe / 5.0 : sum / float(rest + 5);
}

#if MLV_GATHER && defined(GL_ARB_texture_gather)
// The lit taps of one 2 x 2 block of a box kernel (spacing 1) from one gather: the block
// at offset o (texels) from the kernel's lower-left texel base; rec0 is the receiver plane
// (less the bias) at base's centre. Taps beyond the kernel's last row or column (last)
// weigh 0; texels outside the map count as lit, as in mlvTap.
float mlvGatherBlock(sampler2D map, ivec2 size, MlvLightPoint lp, vec2 base, float rec0, vec2 o, float last)
{
  // textureGather's order of the 2 x 2 texels (i, j) up and right of its sample point's
  // lower-left texel: (0, 1), (1, 1), (1, 0), (0, 0).
  vec4 i = o.x + vec4(0.0, 1.0, 1.0, 0.0);
  vec4 j = o.y + vec4(1.0, 1.0, 0.0, 0.0);
  vec4 raw = textureGather(map, (base + o + 1.0) / vec2(size));
  vec4 rec = rec0 + lp.slope.x * i + lp.slope.y * j;
  // exp(depthC * d) >= 1 where geometry was drawn; the cleared background reads 0.
  vec4 occ = mix(log(max(raw, 1.0)) / depthC, vec4(2.0), lessThan(raw, vec4(0.5)));
  vec4 tx = base.x + i;
  vec4 ty = base.y + j;
  vec4 inside = vec4(greaterThanEqual(tx, vec4(0.0))) * vec4(lessThan(tx, vec4(size.x)))
              * vec4(greaterThanEqual(ty, vec4(0.0))) * vec4(lessThan(ty, vec4(size.y)));
  vec4 lit = mix(vec4(1.0), vec4(lessThanEqual(rec, occ)), inside);
  return dot(lit, vec4(lessThanEqual(i, vec4(last))) * vec4(lessThanEqual(j, vec4(last))));
}

// The blocks of the 5x5 box that are not its corners' (those are its probes).
const ivec2 mlvBlocks5[5] = ivec2[5](ivec2(1, 0), ivec2(0, 1), ivec2(1, 1), ivec2(2, 1), ivec2(1, 2));

// The same box as mlvBox at spacing 1 from gathers of 2 x 2 texels: the blocks cover a
// (2h + 2)^2 square from the kernel's lower-left texel. The 3x3 box is its four blocks,
// in straight code. The 5x5 box looks up its four corner blocks first (9 of its taps,
// its corners and the texels beside them: the probes) and its other five blocks only
// where the probes disagree: 4 lookups where they agree (mlvBox: 5), 9 in a penumbra
// (25).
float mlvBoxGather(sampler2D map, ivec2 size, MlvLightPoint lp, int h, float bias)
{
  vec2 base = floor(lp.texel) - float(h);
  float rec0 = lp.depth - bias + dot(lp.slope, base + 0.5 - lp.texel);
  float last = float(2 * h);
  float d = float(2 * h);
  float probe = mlvGatherBlock(map, size, lp, base, rec0, vec2(0.0), last)
              + mlvGatherBlock(map, size, lp, base, rec0, vec2(d, 0.0), last)
              + mlvGatherBlock(map, size, lp, base, rec0, vec2(0.0, d), last)
              + mlvGatherBlock(map, size, lp, base, rec0, vec2(d, d), last);
  float taps = float((2 * h + 1) * (2 * h + 1));
  float probes = h == 1 ? taps : 9.0;
  int rest = h == 1 || probe == 0.0 || probe == probes ? 0 : 5;
  float sum = probe;
  for (int k = 0; k < rest; ++k)
  {
    sum += mlvGatherBlock(map, size, lp, base, rec0, vec2(2 * mlvBlocks5[k]), last);
  }
  return rest == 0 ? probe / probes : sum / taps;
}
#endif

// Tap k of the 16- or the 32-tap Poisson disk (small: a constant at every call).
vec2 mlvDisk(bool small, int k)
{
  return small ? mlvDisk16[k] : mlvDisk32[k];
}

// The taps of a Poisson disk (16 or 32), rotated and scaled by rot; the centre is a probe
// only.
float mlvPoisson(sampler2D map, ivec2 size, MlvLightPoint lp, mat2 rot, float bias, bool small)
{
  float rim = mlvTap(map, size, lp, rot * mlvDisk(small, 0), bias) + mlvTap(map, size, lp, rot * mlvDisk(small, 1), bias)
            + mlvTap(map, size, lp, rot * mlvDisk(small, 2), bias) + mlvTap(map, size, lp, rot * mlvDisk(small, 3), bias);
  float probe = rim + mlvTap(map, size, lp, vec2(0.0), bias);
  int taps = small ? 16 : 32;
  int rest = probe == 0.0 || probe == 5.0 ? 0 : taps - 4;
  float sum = rim;
  for (int k = 0; k < rest; ++k) { sum += mlvTap(map, size, lp, rot * mlvDisk(small, k + 4), bias); }
  return rest == 0 ? probe / 5.0 : sum / float(taps);
}

// 1.0 if the texel at offset off (texels) holds a blocker: a surface nearer the light than
// the receiver; its depth is added to depthSum.
float mlvBlocker(sampler2D map, ivec2 size, MlvLightPoint lp, vec2 off, float bias, inout float depthSum)
{
  ivec2 t = ivec2(floor(lp.texel + off));
  float occ = mlvOccluder(map, t, size);
  bool blocks = occ < mlvReceiver(lp, t) - bias;
  depthSum += blocks ? occ : 0.0;
  return blocks ? 1.0 : 0.0;
}

// Percentage-closer soft shadows for a spherical light of radius mlvLightRadius at the
// light camera's eye. Eye depths z: the cone from the receiver (depth zr) to the light
// has world radius R (zr - z) / zr at depth z, and a world length there covers zr / z
// times the texels it covers at the receiver.
//
// The blocker search (16 rotated Poisson taps) starts with probes: the centre and the
// disk's first eight taps (four on the rim, four inside). Where none of them finds a
// blocker the point counts as lit; where all do, their mean blocker depth stands for the
// search's (the filter's own probes then find the umbra); elsewhere the other eight taps
// complete the search. Five probes (rim and centre) were cheaper but missed the blockers
// of the outer penumbra. The filter is the 16-tap disk, turned as the search's. Against
// the Monte Carlo reference (sweep scene, 2048 map) the MAE is 0.00441 (full search and
// 32-tap filter without early exits: 0.00454), in the penumbra 0.079 (0.073); the
// 32-tap filter cost 10% more frame time for 0.00445 and 0.077.
float mlvPcssFilter(sampler2D map, ivec2 size, MlvLightPoint lp, float bias, float nearZ, float farZ)
{
  float zr = nearZ + lp.depth * (farZ - nearZ);
  float lightTexels = mlvLightRadius * lp.texelsPerWorld;  // light radius, texels at zr
  float search = min(lightTexels * (zr - nearZ) / nearZ, mlvPcssMaxRadius);
  mat2 turn = mlvRotation();
  mat2 rot = turn * search;
  float depthSum = 0.0;
  float blockers = mlvBlocker(map, size, lp, rot * mlvDisk16[0], bias, depthSum)
                 + mlvBlocker(map, size, lp, rot * mlvDisk16[1], bias, depthSum)
                 + mlvBlocker(map, size, lp, rot * mlvDisk16[2], bias, depthSum)
                 + mlvBlocker(map, size, lp, rot * mlvDisk16[3], bias, depthSum)
                 + mlvBlocker(map, size, lp, rot * mlvDisk16[4], bias, depthSum)
                 + mlvBlocker(map, size, lp, rot * mlvDisk16[5], bias, depthSum)
                 + mlvBlocker(map, size, lp, rot * mlvDisk16[6], bias, depthSum)
                 + mlvBlocker(map, size, lp, rot * mlvDisk16[7], bias, depthSum);
  float centreDepth = 0.0;
  float centre = mlvBlocker(map, size, lp, vec2(0.0), bias, centreDepth);
  float probes = blockers + centre;
  int rest = probes == 0.0 || probes == 9.0 ? 0 : 8;
  for (int k = 0; k < rest; ++k) { blockers += mlvBlocker(map, size, lp, rot * mlvDisk16[k + 8], bias, depthSum); }
  float zb = nearZ + (depthSum / max(blockers, 1.0)) * (farZ - nearZ);
  float penumbra = clamp(lightTexels * (zr - zb) / zb, 1.0, mlvPcssMaxRadius);
  return blockers == 0.0 ? 1.0 : mlvPoisson(map, size, lp, turn * penumbra, bias, true);
}

vec2 calcShadow(in vec4 vert, in sampler2D shadowMap, in mat4 shadowTransform, in float attenuation,
                in int shadowParallel, in float sNearZ, in float sFarZ)
{
  float vis = 1.0;
  bool facing = true;
  if ((shadowTransform * vert).w > 0.0)
  {
    ivec2 size = textureSize(shadowMap, 0);
    MlvLightPoint lp = mlvProject(vert, shadowTransform, shadowParallel, sNearZ, sFarZ, size);
    facing = lp.facing;
    if (all(greaterThanEqual(lp.texel, vec2(0.0))) && all(lessThan(lp.texel, vec2(size))))
    {
      float bias = mlvBiasConstant / (sFarZ - sNearZ) + mlvBiasSlope * length(lp.slope);
#if MLV_PCSS
      vis = mlvPcssFilter(shadowMap, size, lp, bias, sNearZ, sFarZ);
#elif MLV_KERNEL == 0
      vis = mlvTap(shadowMap, size, lp, vec2(0.0), bias);
#elif MLV_KERNEL == 3
      vis = mlvPoisson(shadowMap, size, lp, mlvRotation() * mlvRadius, bias, false);
#elif MLV_GATHER && defined(GL_ARB_texture_gather)
      vis = mlvBoxGather(shadowMap, size, lp, MLV_KERNEL, bias);
#else
      vis = mlvBox(shadowMap, size, lp, MLV_KERNEL, mlvRadius, bias);
#endif
    }
  }
  mlvVisSum += facing ? vis : 0.0;
  mlvVisCount += 1;
  return vec2(1.0 - attenuation + attenuation * vis, 0.0);
}

vec2 mlvUnusedVtkCalcShadow(in vec4 vert,
