#pragma once
// The exact image-based-lighting integral, in double precision, on the CPU: the ground truth
// the fast path and the reference mode are measured against (docs/rendering.md#exact-integral).
//
// An equirectangular environment is piecewise constant over its texels. The outgoing
// radiance of the glTF BRDF (Appendix B, single scattering; brdfReference.h) toward v from a
// surface with normal n is
//   Lo = sum over texels i of  L_i * integral over texel i of f(l, v) (n.l) dl,
// which this evaluates texel by texel with each texel's own solid angle. Where the lobe is
// narrow against a texel (small roughness) a texel's integral is taken over a sub-grid of it,
// near the reflection direction and for that material alone (its answer does not depend on
// the others integrated in the same pass), so roughness 0.05 stays a converged integral
// rather than a point sample of a peak. Roughness 0 (a mirror) is the
// delta lobe: F(n.v) times the radiance in the reflection direction, read bilinearly as the
// renderer reads the image for its background and mirrors (a point sample of the
// piecewise-constant image would make every mirror pixel a coin toss at a sun's edge).
//   ExactIntegrator exact(MakeSunEnvironment(...), EnvironmentRotation(-90.0f), 1.0);
//   glm::dvec3 lo = exact.Radiance(material, n, v);
// Thread safe (const after construction); Radiance costs O(texels) (about 5 ms for a 1024 x
// 512 image on one core).
#include <array>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace hdgltf::gl::exact {

/// Linear RGB equirect, rows top (+Y, v = 0) to bottom; u = 0.5 + atan2(e.z, e.x) / (2 pi).
struct EquirectImage {
  int width = 0, height = 0;
  std::vector<float> rgb;
};

/// The same radiance in every direction.
EquirectImage MakeUniformEnvironment(int width, int height, glm::vec3 radiance);
/// Radiance linear in the direction's height: `zenith` at +Y, `nadir` at -Y.
EquirectImage MakeGradientEnvironment(int width, int height, glm::vec3 zenith, glm::vec3 nadir);
/// `background` everywhere but a square of size x size texels of `radiance` centred on polar
/// angle thetaDegrees from +Y (image frame) and column u (0..1).
EquirectImage MakeSunEnvironment(int width, int height, glm::vec3 background, double thetaDegrees, double u,
                                 int size, glm::vec3 radiance);

/// World directions to the image frame for an environment rotation of `degrees` about +Y:
/// the renderer's orientation (environment.h, EnvironmentRotation), so -90 reads the image
/// unrotated.
glm::dmat3 WorldToImage(double degrees);

/// Solid angle of row y's texels (exact band area: (2 pi / W) (cos theta0 - cos theta1)).
double TexelSolidAngle(int y, int width, int height);

/// A glTF metallic-roughness material (KHR_materials_ior / _specular / _sheen / _iridescence as
/// brdfReference.h; sheenColor 0: no sheen layer).
struct Material {
  std::string name;
  std::array<double, 3> baseColor{1, 1, 1};
  double metallic = 0, roughness = 1, ior = 1.5, specularWeight = 1;
  std::array<double, 3> specularColor{1, 1, 1};  ///< KHR_materials_specular: F0 = min(F0(ior) x this, 1)
  /// Written for the fast path as KHR_materials_pbrSpecularGlossiness (diffuse = baseColor /
  /// (1 - max F0), specular = F0, glossiness = 1 - roughness) rather than metallic-roughness.
  bool specularGlossiness = false;
  std::array<double, 3> sheenColor{0, 0, 0};
  double sheenRoughness = 0;
  /// KHR_materials_iridescence: strength (0: no film), film IOR, thickness (nm).
  double iridescence = 0, iridescenceIor = 1.3, iridescenceThickness = 400;
  /// KHR_materials_anisotropy: strength (0: isotropic), rotation from the tangent (radians).
  double anisotropyStrength = 0, anisotropyRotation = 0;
  /// KHR_materials_transmission, thin-walled (brdfReference.h Btdf): what arrives from below
  /// the surface is the environment along each direction.
  double transmission = 0;
  /// KHR_materials_volume: with a thickness > 0 the sphere is solid glass (smooth only): what
  /// the surface transmits is traced through the unit sphere, refracting in and out (Schlick's
  /// Fresnel at the outside angle, total internal reflection, internal reflections summed),
  /// attenuated by Beer-Lambert over each chord. `thickness` is what the fast path is given.
  double thickness = 0, attenuationDistance = 0;
  std::array<double, 3> attenuationColor{1, 1, 1};
  /// KHR_materials_clearcoat: strength (0: no coat) and the coat's roughness (> 0: the coat's
  /// lobe is summed over the texels, no delta); not over a transmissive or mirror base.
  double clearcoat = 0, clearcoatRoughness = 0;
  bool HasSheen() const { return sheenColor[0] > 0 || sheenColor[1] > 0 || sheenColor[2] > 0; }
};

/// The sheen lobe's directional albedo E(mu) at one sheen roughness (reference::SheenAlbedo at
/// kSheenCurveNodes + 1 nodes in mu, linear between them), computed once per roughness per
/// process (thread safe).
double SheenAlbedoAt(double sheenRoughness, double mu);

class ExactIntegrator {
 public:
  /// `worldToImage` takes world directions to the image frame (EnvironmentRotation);
  /// `intensity` scales the radiance.
  ExactIntegrator(const EquirectImage& image, const glm::dmat3& worldToImage, double intensity = 1.0);
  /// Outgoing radiance (linear RGB) toward unit v from a surface with unit normal n (world),
  /// n.v > 0, for each material (one pass over the texels serves them all). `t`: the
  /// surface's tangent, which an anisotropic material's direction is rotated from (zero: any).
  std::vector<glm::dvec3> Radiance(const std::vector<Material>& materials, const glm::dvec3& n,
                                   const glm::dvec3& v, const glm::dvec3& t = glm::dvec3(0.0)) const;
  glm::dvec3 Radiance(const Material& material, const glm::dvec3& n, const glm::dvec3& v,
                      const glm::dvec3& t = glm::dvec3(0.0)) const {
    return Radiance(std::vector<Material>{material}, n, v, t)[0];
  }
  /// The radiance in world direction d (bilinear between texel centres).
  glm::dvec3 Lookup(const glm::dvec3& d) const;

 private:
  struct Texel {
    glm::dvec3 dir;       // world, centre of the texel
    glm::dvec3 energy;    // radiance * solid angle
    double halfSize;      // half the texel's larger angular extent (radians)
    int x, y;
  };
  /// The radiance a solid unit sphere at the origin (KHR_materials_volume) sends back out along
  /// the view ray refracted in at unit normal n (= the entry point) toward v, per unit of light
  /// that enters (the entry's Fresnel and tint are the caller's).
  glm::dvec3 ThroughSolidSphere(const Material& m, const glm::dvec3& n, const glm::dvec3& v) const;
  glm::dvec3 SubTexelIntegral(const Texel& t, const Material& m, const glm::dvec3& n, const glm::dvec3& v,
                              int subdivisions) const;
  std::vector<Texel> _texels;  // those with radiance > 0
  std::vector<glm::dvec3> _radiance;  // every texel, row-major
  glm::dmat3 _worldToImage, _imageToWorld;
  int _width, _height;
};

/// The tangent (dP/du, normalized) at normal n of testenv's UV sphere (MakeUvSphere: u runs
/// with the angle atan2(x, z) about +Y), the frame the renderer derives from its TEXCOORD_0.
glm::dvec3 UvSphereTangent(const glm::dvec3& n);

/// A view of the unit sphere at the origin from a pinhole camera on +Z looking at -Z.
struct SphereView {
  int width = 128, height = 128;
  double distance = 3.2;  ///< camera position (0, 0, distance)
  double yfov = 0.7;      ///< radians
  /// The surface under pixel (x, y) (row 0 at the top) through the point (ox, oy) of it
  /// (pixel units from its top-left corner; the centre by default): false off the sphere;
  /// else the exact normal n and unit direction v toward the camera.
  bool Pixel(int x, int y, glm::dvec3& n, glm::dvec3& v, double ox = 0.5, double oy = 0.5) const;
};

}  // namespace hdgltf::gl::exact
