#pragma once
// The parts of the shared lighting GLSL (shaderGen.h, LightingGlsl), in the order they are
// concatenated: lightingGlsl.cpp's BRDF and lights, the sampled environment terms, the
// transmission part, lightingGlsl.cpp's shading frame and surface response, the reference
// mode and its volume tracing, then hdShade (shadeGlsl.cpp).
// Each is GLSL source text that uses the functions of the parts before it.

namespace hdgltf::gl {

/// What lies behind a transmissive surface, compiled under HD_TRANSMISSION (transmissionGlsl.cpp).
const char* TransmissionGlsl();
/// The fast path's per-pixel sampled environment terms (environmentGlsl.cpp).
const char* EnvironmentSamplingGlsl();
/// The reference mode's integrator, compiled under HD_REFERENCE (referenceGlsl.cpp).
const char* ReferenceModeGlsl();
/// hdShade: the environment term put together and the shading of a point (shadeGlsl.cpp).
const char* ShadeGlsl();
/// The reference mode's path through a volume's traced mesh, compiled under HD_REFERENCE with
/// HD_TRANSMISSION (volumeTraceGlsl.cpp).
const char* VolumeTraceGlsl();

}  // namespace hdgltf::gl
