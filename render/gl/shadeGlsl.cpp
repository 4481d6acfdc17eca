// hdShade, the last part of the shared lighting GLSL (lightingGlslParts.h, LightingGlsl): the
// environment term put together (the split sum or the sampled lobes, the layers, the
// environment's lights, whole or in parts), then the whole shading of a point.
#include "lightingGlslParts.h"

namespace hdgltf::gl {
namespace {

const char* const kShade = R"GLSL(

// The environment's Fresnel-weighted specular albedo for F0: the split sum F0 A + B (the
// glTF BRDF, single scattering), or, with u_iblMultiScatter, the Khronos Sample Renderer's
// compensated form: a roughness-dependent Fresnel (Fdez-Aguera 2019) plus the energy of
// multiple scattering between microfacets.
uniform int u_iblMultiScatter;
vec3 hdIblFresnel(float NdotV, float roughness, vec3 F0, vec2 ab) {
  if (u_iblMultiScatter == 0) return F0 * ab.x + ab.y;
  vec3 Fr = max(vec3(1.0 - roughness), F0) - F0;
  vec3 kS = F0 + Fr * hdPow5(1.0 - NdotV);
  vec3 FssEss = kS * ab.x + ab.y;
  float Ems = 1.0 - (ab.x + ab.y);
  vec3 Favg = F0 + (1.0 - F0) / 21.0;
  return FssEss + Ems * FssEss * Favg / (1.0 - Favg * Ems);
}

// The weight of a compact light's core (hdSpreadD) for a lobe of alpha `alpha`: a sampled lobe
// takes hdEnvCompactImageShare of the light from its image and the core the rest; a lobe of
// the maps takes the light where the maps carry it (`weight`) and hdEnvLightTake elsewhere.
float hdEnvCompactCore(float alpha, bool sampled, float weight) {
  if (sampled) return 1.0 - hdEnvCompactImageShare(alpha) / max(1.0 - hdSpreadTail(alpha, u_envCompactSpread), 1e-6);
  return mix(hdEnvLightTake(alpha), 1.0, weight);
}

vec3 hdShade(SurfaceInputs s, vec3 p) {
  ShadeFrame f = hdShadeFrame(s, p);
  vec3 color = vec3(0.0);
  for (int i = 0; i < hdLightCount(); ++i) {
    vec3 l;
    vec3 radiance = hdLightAt(i, p, l);
    color += hdSurfaceResponse(s, f, l, 0.0, 0.0) * radiance;
  }
  // Indirect light from the environment; occlusion applies to it only, as the Khronos Sample
  // Renderer does.
#ifdef HD_REFERENCE
  vec3 ambient = hdReferenceEnvironment(s, f);
#else
  // The tabulated DFG terms; the specular radiance is the sampled lobe or the split sum's
  // prefiltered maps, the same layering.
  vec3 abt = hdEnvBrdf(f.NdotV, f.roughness);
  vec2 ab = abt.xy;
  float q = (s.ior - 1.0) / (s.ior + 1.0);
  vec3 f0 = min(vec3(q * q) * s.specularColor, vec3(1.0));
  vec3 specD = hdIblFresnel(f.NdotV, f.roughness, f0, ab);
  // The diffuse lobe keeps 1 - w max Fr(V.H) of each direction's light (Appendix B); over a
  // cosine-weighted hemisphere that is 1 - w (F0 + (1 - F0) T) with F0 the largest channel.
  // The Khronos-compatible mode keeps that renderer's 1 - w max(F0 A + B).
  float f0max = hdMax3(f0);
  float diffuseWeight = u_iblMultiScatter == 0 ? 1.0 - s.specular * (f0max + (1.0 - f0max) * abt.z) : 1.0 - s.specular * hdMax3(specD);
  vec3 specMetal = hdIblFresnel(f.NdotV, f.roughness, s.baseColor, ab);
  // A plain dielectric keeps the split sum: its lobe (F0 = 0.04 for IOR 1.5) already meets
  // the exact integral's bounds that way (docs/rendering.md#exact-integral), at no sampling
  // cost. A dielectric whose specular is a large part of it (a colored or high F0:
  // KHR_materials_specular, KHR_materials_pbrSpecularGlossiness) samples it, as a metal does.
  // KHR_materials_iridescence samples it too: the film's Fresnel is no split-sum term.
  vec3 irid = hdIridescence(s);
  // So does KHR_materials_anisotropy: the maps are prefiltered for isotropic lobes.
  bool sampled = u_envSpecularSamples > 0 && u_iblMultiScatter == 0 &&
                 (f.metallic > 0.0 || s.specular * f0max > 0.1 || irid.x > 0.0 || f.aniso > 0.0);
  // An anisotropic lobe's reach is its wider alpha's.
  float lobeRoughness = f.aniso > 0.0 ? sqrt(f.alphaT) : f.roughness;
  float specularWeight = s.specular;  // of the dielectric lobe (1: the film's Fd carries it)
#ifdef HD_IRIDESCENCE
  // The film's directional albedo where its lobe is a mirror or prefiltered: Fd and Fm at N.V
  // times the lobe's energy A + B (the Khronos Sample Renderer's form, at N.V).
  vec3 irD = vec3(0.0), irM = vec3(0.0);
  if (irid.x > 0.0) {
    irD = hdDielectricFresnel(f.NdotV, f0, s.specular, irid) * (ab.x + ab.y);
    irM = mix(hdIblFresnel(f.NdotV, f.roughness, s.baseColor, ab), hdIridescentFresnel(irid.y, s.baseColor, irid.z, f.NdotV) * (ab.x + ab.y), irid.x);
    diffuseWeight -= hdIridescentDiffuseExcess(f.NdotV, f0, s.specular, irid);
    specularWeight = 1.0;
  }
#endif
  // A narrow lobe (hdEnvNarrowLobe) is the image's whole: no samples of the source cube.
  bool narrow = sampled && hdEnvNarrowLobe(lobeRoughness * lobeRoughness);
  float sampledWeight = narrow ? 0.0 : sampled ? hdEnvSampledWeight(lobeRoughness) : hdEnvPrefilteredWeight(f.roughness);
  // KHR_materials_sheen scales the base by 1 - m max(E(N.V), E(N.L)) per direction: the
  // sampled lobe per sample, a mirror at N.L = N.V, the prefiltered lobe by its mean, which
  // moves from E(N.V) (smooth) toward the cosine-weighted mean (the table's G) as alpha grows.
  float sheenMirror = 1.0, sheenLobe = 1.0;
  if (f.sheenMax > 0.0) {
    sheenMirror = max(0.0, 1.0 - f.sheenMax * f.sheenE.r);
    sheenLobe = max(0.0, 1.0 - f.sheenMax * mix(f.sheenE.r, f.sheenE.g, f.roughness * f.roughness));
  }
  if (sampled && (sampledWeight > 0.0 || narrow)) {
    // The lobe for the true view, sampled per pixel; below the source cube's texel it blends
    // with the mirror image (hdEnvSampledWeight), as hdEnvironment does below the chain.
    vec3 sx, sy, id, im;
    hdEnvSpecularSampled(f.n, f.v, f.NdotV, f.roughness * f.roughness, ab, vec3(f.sheenMax, f.sheenE.r, f.sheenRough),
                         vec4(f.ta, f.aniso > 0.0 ? f.alphaT : 0.0), sx, sy HD_IRID_ARGS(irid, f0, s.specular, s.baseColor, id, im));
    // The samples read the source cube, which holds none of the compact lights; the image as
    // the lobe sees it carries the part below the cube's texel and the part of the compact
    // lights the lights leave.
    vec3 image = sheenMirror * u_envIntensity * hdEnvLobeImage(f.n, f.v, lobeRoughness * lobeRoughness, 1.0 - sampledWeight);
    specD = sampledWeight * (f0 * sx + sy) + image * specD;
    specMetal = sampledWeight * (s.baseColor * sx + sy) + image * specMetal;
#ifdef HD_IRIDESCENCE
    if (irid.x > 0.0) {
      specD = sampledWeight * id + image * irD;
      specMetal = sampledWeight * im + image * irM;
    }
#endif
  } else {
    vec3 dir = hdSpecularDirection(f.n, f.v, f.roughness);
#ifdef HD_ANISOTROPY
    // Without per-pixel samples (--env-specular-samples 0, --ibl-multiscatter), an anisotropic
    // lobe reads the isotropic maps in a bent direction: the normal leans toward the one that
    // faces the view while orthogonal to the smoother axis ba, the more the stronger and
    // smoother the lobe (the bent-normal approximation, in the convention Filament and the
    // Khronos Sample Renderer use; docs/rendering.md#anisotropy).
    if (f.aniso > 0.0) {
      vec3 across = cross(f.ba, f.v);
      vec3 facing = cross(across, f.ba);
      float keep = 1.0 - f.aniso * (1.0 - f.roughness);
      keep *= keep;
      vec3 bent = hdSafeNormalize(mix(facing, f.n, keep * keep), f.n);
      dir = hdSpecularDirection(bent, f.v, f.roughness);
    }
#endif
    vec3 prefiltered = hdEnvironment(dir, f.roughness) * sheenLobe;
    specD *= prefiltered;
    specMetal *= prefiltered;
#ifdef HD_IRIDESCENCE
    if (irid.x > 0.0) {
      specD = irD * prefiltered;
      specMetal = irM * prefiltered;
    }
#endif
  }
  vec3 diffuseAmbient = diffuseWeight * s.baseColor * hdEnvironmentIrradiance(f.n);
#ifdef HD_TRANSMISSION
  // KHR_materials_transmission: the base is mix(diffuse, specular BTDF, transmission). The
  // BTDF is the reflection lobe mirrored through the surface, so its split sum is the lobe's:
  // the integral of (1 - w max Fr(V.H)) D V |N.L| is (A + B) - w (max(F0) A + B) at its
  // roughness, times the light behind (hdTransmittedRadiance) and the volume's attenuation.
  // A thin wall's lobe is sampled per pixel as the reflection's is (the prefiltered maps
  // assume N = V = R, which biases glossy lobes under bright regions); through a volume the
  // light is read along the eye's ray to the exit point, prefiltered.
  if (f.transmission > 0.0) {
    vec2 abT = hdEnvBrdf(f.NdotV, f.transRough).xy;
    float keepT = max(0.0, abT.x + abT.y - s.specular * (f0max * abT.x + abT.y));
    bool sampledT = u_envSpecularSamples > 0 && u_iblMultiScatter == 0 && s.thickness <= 0.0;
    f.transLightWeight = sampledT ? hdEnvSampledWeight(f.transRough) : hdEnvPrefilteredWeight(f.transRough);
    // The sampled thin lobe reads the source cube's RGB only: the lights carry all of an extended one.
    f.transExtendedWeight = sampledT ? f.transLightWeight : hdEnvPrefilteredExtendedWeight(f.transRough);
    vec3 envT = vec3(0.0);
    if (s.thickness <= 0.0) {
      vec3 d = hdSpecularDirection(f.n, f.v, f.transRough);
      if (sampledT && f.transLightWeight > 0.0) {
        vec3 tx, ty;
        hdEnvTransmittedSampled(f.n, f.v, f.NdotV, f.transRough * f.transRough, abT, tx, ty);
        vec3 straight = f.transLightWeight < 1.0 ? u_envIntensity * hdEnvMirror(u_envRotation * -f.v, f.transRough * f.transRough) : vec3(0.0);
        envT = mix(keepT * straight, tx * (1.0 - s.specular * f0max) + ty * (1.0 - s.specular), f.transLightWeight);
      } else {
        envT = keepT * hdEnvironment(d - 2.0 * dot(f.n, d) * f.n, f.transRough);
      }
    }
    vec3 behind = hdTransmittedRadiance(f.n, f.v, p, f.volumeRay, f.transRough, s.ior, s.thickness, s.dispersion, keepT, envT);
    diffuseAmbient = mix(diffuseAmbient, s.baseColor * f.attenuation * behind, f.transmission);
  }
#endif
  vec3 specularAmbient = mix(specularWeight * specD, specMetal, f.metallic);
#ifdef HD_SHEEN
  // Sheen: the diffuse base under it keeps 1 - m times the cosine-weighted mean of
  // max(E(N.V), E(N.L)) (the table's G), weighted by the light each direction brings (the
  // sheen samples' baseKeep; the specular lobe is scaled above, the environment lights per
  // direction); the sheen lobe's own environment term is sampled.
  vec3 sheenAmbient = vec3(0.0);
  if (f.sheenMax > 0.0) {
    vec3 baseKeep;
    sheenAmbient = s.sheenColor * hdEnvSheenSampled(f.n, f.v, f.NdotV, f.sheenRough, f.sheenE.r, f.sheenMax, baseKeep);
    diffuseAmbient *= max(0.0, 1.0 - f.sheenMax * f.sheenE.g) * baseKeep;
  }
  vec3 wide = (1.0 - f.metallic) * diffuseAmbient + sheenAmbient;
#else
  vec3 wide = (1.0 - f.metallic) * diffuseAmbient;
#endif
  vec3 ambient = wide + specularAmbient;
  // KHR_materials_clearcoat: the coated material is mix(material, coat, clearcoat Fc(V.H)) per
  // direction (F0 0.04). The coat's lobe is the split sum 0.04 A + B of its own roughness
  // (sampled per pixel as a metal's lobe is: over black it is a glossy lobe alone), and what
  // the base keeps is 1 - clearcoat times Fc's mean over the base's lobe: over the cosine-
  // weighted hemisphere 0.04 + 0.96 T (the table's T, at N_c.V) for the diffuse and sheen,
  // over the specular lobe 0.04 + 0.96 B / (A + B). The Khronos-compatible mode keeps that
  // renderer's Fc(N_c.V) for all of it.
  float coatSampledWeight = 0.0;
  bool coatSampled = false;
  if (f.coat > 0.0) {
    vec3 abtc = hdEnvBrdf(f.NcdotV, f.coatRough);
    vec3 dirC = hdSpecularDirection(f.nc, f.v, f.coatRough);
    if (u_iblMultiScatter != 0) {
      ambient = mix(ambient, hdEnvironment(dirC, f.coatRough) * (abtc.x + abtc.y), f.coat);
      coatSampledWeight = hdEnvPrefilteredWeight(f.coatRough);
    } else {
      float alphaC = f.coatRough * f.coatRough;
      float coatScale = 0.04 * abtc.x + abtc.y;
      coatSampled = u_envSpecularSamples > 0;
      bool coatNarrow = coatSampled && hdEnvNarrowLobe(alphaC);
      coatSampledWeight = coatNarrow ? 0.0 : coatSampled ? hdEnvSampledWeight(f.coatRough) : hdEnvPrefilteredWeight(f.coatRough);
      vec3 coatEnv;
      if (coatSampled && (coatSampledWeight > 0.0 || coatNarrow)) {
        vec3 cx, cy, cid, cim;
        hdEnvSpecularSampled(f.nc, f.v, f.NcdotV, alphaC, abtc.xy, vec3(0.0), vec4(f.ta, 0.0), cx, cy
                             HD_IRID_ARGS(vec3(0.0), vec3(0.04), 1.0, vec3(0.0), cid, cim));
        vec3 imageC = u_envIntensity * hdEnvLobeImage(f.nc, f.v, alphaC, 1.0 - coatSampledWeight);
        coatEnv = coatSampledWeight * (0.04 * cx + cy) + imageC * coatScale;
      } else {
        coatEnv = hdEnvironment(dirC, f.coatRough) * coatScale;
      }
      float keepWide = 1.0 - f.clearcoat * (0.04 + 0.96 * abtc.z);
      float keepSpecular = 1.0 - f.clearcoat * (0.04 + 0.96 * ab.y / max(ab.x + ab.y, 1e-6));
      ambient = keepWide * wide + keepSpecular * specularAmbient + f.clearcoat * coatEnv;
    }
  }
  // Each lobe's specular part of a light is what the images it reads leave out. A compact
  // light is in none of the source cube and the prefiltered maps, and in the mirror image
  // less hdEnvLightTake: the light carries the samples' or the maps' share of the lobe and
  // that take of the rest. An extended light is in the mirror image whole and in the maps
  // and the source cube in part: the light carries the share of its specular that the
  // lobe's samples (hdEnvExtendedLightShare) or the maps at its roughness
  // (hdEnvPrefilteredExtendedWeight) leave out. The coat and the transmitted lobe likewise,
  // at their own roughness.
  float extendedSpecular = sampled ? sampledWeight * hdEnvExtendedLightShare(lobeRoughness * lobeRoughness)
                                   : hdEnvPrefilteredExtendedWeight(f.roughness);
  float coatAlpha = f.coatRough * f.coatRough;
  float coatExtended = coatSampled ? coatSampledWeight * hdEnvExtendedLightShare(coatAlpha) : hdEnvPrefilteredExtendedWeight(f.coatRough);
  float lobeAlpha = lobeRoughness * lobeRoughness;
  float compactSpecular = hdEnvCompactCore(lobeAlpha, sampled, sampledWeight);
  float compactCoat = hdEnvCompactCore(coatAlpha, coatSampled, coatSampledWeight);
  float compactTrans = mix(hdEnvLightTake(f.transRough * f.transRough), 1.0, f.transLightWeight);
  // An extended light's parts take hdEnvLightPartShare of each lobe's share, the whole light the rest.
  float partBase = hdEnvLightPartShare(lobeRoughness * lobeRoughness), partCoat = hdEnvLightPartShare(f.coatRough * f.coatRough),
        partTrans = hdEnvLightPartShare(f.transRough * f.transRough);
  for (int i = 0; i < min(u_envLightCount, HD_MAX_ENV_LIGHTS); ++i) {
    vec4 ds = u_envLightDirSpread[i], ee = u_envLightEnergyExtended[i];
    vec3 response;
    if (ee.a > 1.5) {
      response = hdEnvLightResponse(s, f, ds.xyz, ds.w, extendedSpecular * partBase, coatExtended * partCoat, f.transExtendedWeight * partTrans, 1.0);
    } else if (ee.a > 0.5) {
      response = hdEnvLightResponse(s, f, ds.xyz, ds.w, extendedSpecular * (1.0 - partBase), coatExtended * (1.0 - partCoat),
                                    f.transExtendedWeight * (1.0 - partTrans), 0.0);
    } else {
      // The lobes' share of the light weights its core, not its tail (hdSpreadD, hdEnvMirror).
      f.lightCore = compactSpecular;
      f.coatLightCore = compactCoat;
      response = hdEnvLightResponse(s, f, ds.xyz, ds.w, 1.0, 1.0, compactTrans, 1.0);
      f.lightCore = -1.0;
      f.coatLightCore = -1.0;
    }
    ambient += response * ee.rgb;
  }
#endif
  color += ambient * s.occlusion;
  return color + s.emissive * (1.0 - f.coat);
}
)GLSL";

}  // namespace

const char* ShadeGlsl() { return kShade; }

}  // namespace hdgltf::gl
