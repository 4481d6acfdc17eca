#include "deform.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <tiny_gltf.h>

#include "accessorReader.h"

namespace hdgltf::gltf {

glm::dmat4 NodeLocalTransform(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data());  // column-major (§5.25)
  glm::dmat4 m(1.0);
  if (n.translation.size() == 3) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) {
    // glTF quaternions are (x, y, z, w); glm::dquat's constructor takes w first.
    m *= glm::mat4_cast(glm::normalize(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2])));
  }
  if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
  return m;
}

namespace {

Error Fail(const std::string& message, const std::string& file, const std::string& pointer) {
  return MakeError(ErrorCode::InvalidGltf, message, file, pointer);
}

// Index k of the key interval holding t and the blend u in [0, 1].
void FindKey(const std::vector<float>& times, double t, std::size_t& k, double& u) {
  if (t <= times.front()) {
    k = 0;
    u = 0.0;
    return;
  }
  if (t >= times.back()) {
    k = times.size() - 1;
    u = 0.0;
    return;
  }
  k = std::size_t(std::upper_bound(times.begin(), times.end(), float(t)) - times.begin()) - 1;
  const double dt = double(times[k + 1]) - double(times[k]);
  u = dt > 0.0 ? std::clamp((t - double(times[k])) / dt, 0.0, 1.0) : 0.0;
}

}  // namespace

Expected<int> ApplyAnimations(tinygltf::Model& model, double time, const std::string& file) {
  int applied = 0;
  for (std::size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& anim = model.animations[a];
    for (std::size_t c = 0; c < anim.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = anim.channels[c];
      const std::string ptr = "/animations/" + std::to_string(a) + "/channels/" + std::to_string(c);
      if (ch.target_node < 0) continue;  // e.g. KHR_animation_pointer targets: not posed here
      if (std::size_t(ch.target_node) >= model.nodes.size()) return Fail("target node does not exist", file, ptr + "/target/node");
      if (ch.sampler < 0 || std::size_t(ch.sampler) >= anim.samplers.size()) return Fail("sampler does not exist", file, ptr + "/sampler");
      const tinygltf::AnimationSampler& s = anim.samplers[ch.sampler];
      const std::string sptr = "/animations/" + std::to_string(a) + "/samplers/" + std::to_string(ch.sampler);
      tinygltf::Node& node = model.nodes[ch.target_node];
      if (node.matrix.size() == 16) continue;  // §3.11: animated nodes must use TRS; the matrix stays
      int comps = 0;
      if (ch.target_path == "translation" || ch.target_path == "scale") comps = 3;
      else if (ch.target_path == "rotation") comps = 4;
      else if (ch.target_path == "weights") {
        if (node.mesh < 0 || std::size_t(node.mesh) >= model.meshes.size() || model.meshes[node.mesh].primitives.empty()) continue;
        comps = int(model.meshes[node.mesh].primitives[0].targets.size());
        if (comps == 0) continue;
      } else {
        continue;  // unknown path: ignored
      }
      auto times = ReadAccessorFloats(model, s.input, 1, file);
      if (!times) return times.error();
      auto values = ReadAccessorFloats(model, s.output, 0, file);
      if (!values) return values.error();
      if (times->empty()) return Fail("sampler has no keyframes", file, sptr + "/input");
      for (std::size_t i = 0; i < times->size(); ++i) {
        if (!std::isfinite((*times)[i]) || (i > 0 && (*times)[i] < (*times)[i - 1])) {
          return Fail("keyframe times must be finite and increasing", file, "/accessors/" + std::to_string(s.input));
        }
      }
      const bool cubic = s.interpolation == "CUBICSPLINE";
      const bool step = s.interpolation == "STEP";
      const std::size_t perKey = std::size_t(comps) * (cubic ? 3 : 1);
      if (values->size() != times->size() * perKey) {
        return Fail("output holds " + std::to_string(values->size()) + " values, expected " + std::to_string(times->size() * perKey),
                    file, sptr + "/output");
      }
      std::size_t k = 0;
      double u = 0.0;
      FindKey(*times, time, k, u);
      const std::size_t n = std::size_t(comps);
      auto at = [&](std::size_t key, std::size_t part, std::size_t i) { return double((*values)[key * perKey + part * n + i]); };
      std::vector<double> out(n);
      const std::size_t valuePart = cubic ? 1 : 0;
      if (u == 0.0 || step) {
        for (std::size_t i = 0; i < n; ++i) out[i] = at(k, valuePart, i);
      } else if (cubic) {
        // Appendix C: Hermite spline with tangents scaled by the key interval.
        const double td = double((*times)[k + 1]) - double((*times)[k]);
        const double u2 = u * u, u3 = u2 * u;
        for (std::size_t i = 0; i < n; ++i) {
          out[i] = (2 * u3 - 3 * u2 + 1) * at(k, 1, i) + (u3 - 2 * u2 + u) * td * at(k, 2, i) + (-2 * u3 + 3 * u2) * at(k + 1, 1, i) +
                   (u3 - u2) * td * at(k + 1, 0, i);
        }
      } else if (ch.target_path == "rotation") {
        const glm::dquat q0(at(k, 0, 3), at(k, 0, 0), at(k, 0, 1), at(k, 0, 2));
        const glm::dquat q1(at(k + 1, 0, 3), at(k + 1, 0, 0), at(k + 1, 0, 1), at(k + 1, 0, 2));
        const glm::dquat q = glm::slerp(glm::normalize(q0), glm::normalize(q1), u);  // shortest path
        out = {q.x, q.y, q.z, q.w};
      } else {
        for (std::size_t i = 0; i < n; ++i) out[i] = (1.0 - u) * at(k, 0, i) + u * at(k + 1, 0, i);
      }
      if (ch.target_path == "rotation") {
        const double len = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
        if (len > 0.0) for (double& v : out) v /= len;
        node.rotation = out;
      } else if (ch.target_path == "translation") {
        node.translation = out;
      } else if (ch.target_path == "scale") {
        node.scale = out;
      } else {
        node.weights = out;
      }
      ++applied;
    }
  }
  return applied;
}

std::vector<glm::dmat4> ComputeGlobalTransforms(const tinygltf::Model& model) {
  const std::size_t n = model.nodes.size();
  std::vector<int> parent(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    for (int c : model.nodes[i].children) {
      if (c >= 0 && std::size_t(c) < n && parent[c] < 0 && std::size_t(c) != i) parent[c] = int(i);
    }
  }
  std::vector<glm::dmat4> global(n, glm::dmat4(1.0));
  std::vector<char> state(n, 0);  // 0 todo, 1 in progress, 2 done
  for (std::size_t i = 0; i < n; ++i) {
    // Walk up to the first finished ancestor, then down; a cycle stops the walk.
    std::vector<int> chain;
    int k = int(i);
    while (k >= 0 && state[k] == 0) {
      state[k] = 1;
      chain.push_back(k);
      k = parent[k];
    }
    glm::dmat4 base = k >= 0 && state[k] == 2 ? global[k] : glm::dmat4(1.0);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      base = base * NodeLocalTransform(model.nodes[*it]);
      global[*it] = base;
      state[*it] = 2;
    }
  }
  return global;
}

std::vector<double> MorphWeights(const tinygltf::Model& model, int nodeIndex) {
  const tinygltf::Node& node = model.nodes[nodeIndex];
  if (!node.weights.empty()) return node.weights;
  if (node.mesh >= 0 && std::size_t(node.mesh) < model.meshes.size()) return model.meshes[node.mesh].weights;
  return {};
}

Expected<void> ApplyMorphTargets(const tinygltf::Model& model, int meshIndex, int primIndex, const std::vector<double>& weights,
                                 DeformArrays& arrays, const std::string& file) {
  const tinygltf::Primitive& prim = model.meshes[meshIndex].primitives[primIndex];
  const std::size_t count = arrays.points.size();
  for (std::size_t t = 0; t < prim.targets.size() && t < weights.size(); ++t) {
    const double w = weights[t];
    if (w == 0.0 || !std::isfinite(w)) continue;
    const std::string ptr = "/meshes/" + std::to_string(meshIndex) + "/primitives/" + std::to_string(primIndex) + "/targets/" + std::to_string(t);
    for (const auto& [name, accessor] : prim.targets[t]) {
      std::vector<glm::vec3>* dst3 = name == "POSITION" ? &arrays.points : name == "NORMAL" ? &arrays.normals : nullptr;
      const bool tangent = name == "TANGENT";
      if (!dst3 && !tangent) continue;  // TEXCOORD_n / COLOR_n targets: not applied (documented)
      if ((dst3 && dst3->empty()) || (tangent && arrays.tangents.empty())) continue;
      auto d = ReadAccessorFloats(model, accessor, 3, file);
      if (!d) return d.error();
      if (d->size() != count * 3) return Fail("morph target " + name + " count differs from POSITION", file, ptr + "/" + name);
      const float wf = float(w);
      for (std::size_t v = 0; v < count; ++v) {
        const glm::vec3 delta((*d)[v * 3], (*d)[v * 3 + 1], (*d)[v * 3 + 2]);
        if (dst3) (*dst3)[v] += wf * delta;
        else arrays.tangents[v] += glm::vec4(wf * delta, 0.0f);
      }
    }
  }
  for (auto& n : arrays.normals) {
    const float len = glm::length(n);
    if (len > 0.0f) n /= len;
  }
  return {};
}

Expected<void> ApplySkin(const tinygltf::Model& model, int nodeIndex, int meshIndex, int primIndex,
                         const std::vector<glm::dmat4>& globals, DeformArrays& arrays, const std::string& file) {
  const tinygltf::Node& node = model.nodes[nodeIndex];
  const std::string nptr = "/nodes/" + std::to_string(nodeIndex) + "/skin";
  if (node.skin < 0 || std::size_t(node.skin) >= model.skins.size()) return Fail("skin does not exist", file, nptr);
  const tinygltf::Skin& skin = model.skins[node.skin];
  const std::string sptr = "/skins/" + std::to_string(node.skin);
  const std::size_t jointCount = skin.joints.size();
  if (jointCount == 0) return Fail("skin has no joints", file, sptr + "/joints");
  std::vector<glm::dmat4> joint(jointCount);
  std::vector<float> ibm;
  if (skin.inverseBindMatrices >= 0) {
    auto r = ReadAccessorFloats(model, skin.inverseBindMatrices, 16, file);
    if (!r) return r.error();
    if (r->size() < jointCount * 16) return Fail("fewer inverse bind matrices than joints", file, sptr + "/inverseBindMatrices");
    ibm = std::move(*r);
  }
  for (std::size_t j = 0; j < jointCount; ++j) {
    const int jn = skin.joints[j];
    if (jn < 0 || std::size_t(jn) >= model.nodes.size()) return Fail("joint node does not exist", file, sptr + "/joints/" + std::to_string(j));
    glm::dmat4 inv(1.0);
    if (!ibm.empty()) inv = glm::dmat4(glm::make_mat4(ibm.data() + j * 16));
    joint[j] = globals[jn] * inv;
  }
  const tinygltf::Primitive& prim = model.meshes[meshIndex].primitives[primIndex];
  const std::string pptr = "/meshes/" + std::to_string(meshIndex) + "/primitives/" + std::to_string(primIndex) + "/attributes/";
  const std::size_t count = arrays.points.size();
  std::vector<glm::dmat4> skinMatrix(count, glm::dmat4(0.0));
  std::vector<double> weightSum(count, 0.0);
  for (int set = 0;; ++set) {
    auto ji = prim.attributes.find("JOINTS_" + std::to_string(set));
    auto wi = prim.attributes.find("WEIGHTS_" + std::to_string(set));
    if (ji == prim.attributes.end() || wi == prim.attributes.end()) break;
    auto joints = ReadAccessorFloats(model, ji->second, 4, file);
    if (!joints) return joints.error();
    auto weights = ReadAccessorFloats(model, wi->second, 4, file);
    if (!weights) return weights.error();
    if (joints->size() != count * 4) return Fail("JOINTS count differs from POSITION", file, pptr + ji->first);
    if (weights->size() != count * 4) return Fail("WEIGHTS count differs from POSITION", file, pptr + wi->first);
    for (std::size_t v = 0; v < count; ++v) {
      for (int k = 0; k < 4; ++k) {
        const double w = (*weights)[v * 4 + k];
        if (w == 0.0) continue;
        const float jf = (*joints)[v * 4 + k];
        if (!(jf >= 0.0f) || std::size_t(jf) >= jointCount) {
          return Fail("joint index " + std::to_string(jf) + " exceeds the skin's " + std::to_string(jointCount) + " joints", file,
                      pptr + ji->first);
        }
        skinMatrix[v] += w * joint[std::size_t(jf)];
        weightSum[v] += w;
      }
    }
  }
  // Vertices without weights follow the mesh node (a safe reading of an invalid asset).
  const glm::dmat4 nodeGlobal = globals[nodeIndex];
  for (std::size_t v = 0; v < count; ++v) {
    const glm::dmat4& m = weightSum[v] > 0.0 ? skinMatrix[v] : nodeGlobal;
    arrays.points[v] = glm::vec3(m * glm::dvec4(glm::dvec3(arrays.points[v]), 1.0));
    const glm::dmat3 linear(m);
    if (!arrays.normals.empty()) {
      const glm::dvec3 n = glm::transpose(glm::inverse(linear)) * glm::dvec3(arrays.normals[v]);
      const double len = glm::length(n);
      arrays.normals[v] = len > 0.0 ? glm::vec3(n / len) : arrays.normals[v];
    }
    if (!arrays.tangents.empty()) {
      const glm::dvec3 t = linear * glm::dvec3(glm::vec3(arrays.tangents[v]));
      const double len = glm::length(t);
      if (len > 0.0) arrays.tangents[v] = glm::vec4(glm::vec3(t / len), arrays.tangents[v].w);
    }
  }
  return {};
}

}  // namespace hdgltf::gltf
