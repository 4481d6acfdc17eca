#pragma once
// The parts of the shared lighting GLSL (shaderGen.h, LightingGlsl), in the order they are
// concatenated: lightingGlsl.cpp's BRDF and lights, these two, then lightingGlsl.cpp's hdShade.
// Each is GLSL source text that uses the functions of the parts before it.

namespace hdgltf::gl {

/// The fast path's per-pixel sampled environment terms (environmentGlsl.cpp).
const char* EnvironmentSamplingGlsl();
/// The reference mode's integrator, compiled under HD_REFERENCE (referenceGlsl.cpp).
const char* ReferenceModeGlsl();

}  // namespace hdgltf::gl
