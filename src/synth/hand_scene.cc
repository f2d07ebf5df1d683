#include "gausshand/synth/hand_scene.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "gausshand/core/parts.h"
#include "gausshand/synth/sensor_noise.h"

namespace gausshand {
namespace {

enum Material : uint8_t { kSkin = 0, kWall = 1, kTable = 2, kBox = 3, kSphere = 4, kCup = 5, kHead = 6 };

void AddQuad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
             const Eigen::Vector3f& d, std::vector<Eigen::Vector3f>* v, std::vector<Eigen::Vector3f>* n,
             std::vector<std::array<int, 3>>* tris, int vertex_base) {
  const int i = vertex_base + static_cast<int>(v->size());
  const Eigen::Vector3f normal = (b - a).cross(d - a).normalized();
  for (const auto& p : {a, b, c, d}) {
    v->push_back(p);
    n->push_back(normal);
  }
  tris->push_back({i, i + 1, i + 2});
  tris->push_back({i, i + 2, i + 3});
}

// A subdivided quad (grid) so that clipping and interpolation stay well conditioned.
void AddGrid(const Eigen::Vector3f& origin, const Eigen::Vector3f& du, const Eigen::Vector3f& dv,
             int nu, int nv, std::vector<Eigen::Vector3f>* v, std::vector<Eigen::Vector3f>* n,
             std::vector<std::array<int, 3>>* tris, int vertex_base) {
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const Eigen::Vector3f p = origin + du * (static_cast<float>(i) / nu) + dv * (static_cast<float>(j) / nv);
      AddQuad(p, p + du / nu, p + du / nu + dv / nv, p + dv / nv, v, n, tris, vertex_base);
    }
}

// A box with half-extents `half` (metres, along the columns of R) about `centre`.
void AddBox(const Eigen::Vector3f& centre, const Eigen::Vector3f& half, const Eigen::Matrix3f& R,
            std::vector<Eigen::Vector3f>* v, std::vector<Eigen::Vector3f>* n,
            std::vector<std::array<int, 3>>* tris, int vertex_base) {
  for (int axis = 0; axis < 3; ++axis)
    for (float sign : {-1.0f, 1.0f}) {
      Eigen::Vector3f nn = Eigen::Vector3f::Zero();
      nn[axis] = sign;
      Eigen::Vector3f a = Eigen::Vector3f::Zero(), b = Eigen::Vector3f::Zero();
      a[(axis + 1) % 3] = 1.0f;
      b[(axis + 2) % 3] = 1.0f;
      const Eigen::Vector3f c = centre + R * nn.cwiseProduct(half);
      const Eigen::Vector3f ra = R * a.cwiseProduct(half), rb = R * b.cwiseProduct(half);
      AddQuad(c - ra - rb, c + ra - rb, c + ra + rb, c - ra + rb, v, n, tris, vertex_base);
    }
}

// An upright (axis along camera y) cylinder closed at both ends; `base` is the centre of
// its bottom (larger y), `height` goes towards -y.
void AddCylinder(const Eigen::Vector3f& base, float radius, float height, int segments,
                 std::vector<Eigen::Vector3f>* v, std::vector<Eigen::Vector3f>* n,
                 std::vector<std::array<int, 3>>* tris, int vertex_base) {
  const int first = vertex_base + static_cast<int>(v->size());
  for (int ring = 0; ring < 2; ++ring)
    for (int s = 0; s < segments; ++s) {
      const double phi = 2.0 * M_PI * s / segments;
      const Eigen::Vector3f dir(static_cast<float>(std::cos(phi)), 0.0f, static_cast<float>(std::sin(phi)));
      v->push_back(base + radius * dir - Eigen::Vector3f(0, ring * height, 0));
      n->push_back(dir);
    }
  for (int s = 0; s < segments; ++s) {
    const int a = first + s, b = first + (s + 1) % segments;
    tris->push_back({a, b, a + segments});
    tris->push_back({b, b + segments, a + segments});
  }
  for (int ring = 0; ring < 2; ++ring) {  // caps
    const int centre = vertex_base + static_cast<int>(v->size());
    v->push_back(base - Eigen::Vector3f(0, ring * height, 0));
    n->emplace_back(0.0f, ring == 0 ? 1.0f : -1.0f, 0.0f);
    for (int s = 0; s < segments; ++s)
      tris->push_back({centre, first + ring * segments + s, first + ring * segments + (s + 1) % segments});
  }
}

void AddSphere(const Eigen::Vector3f& centre, float radius, int rings, int segments,
               std::vector<Eigen::Vector3f>* v, std::vector<Eigen::Vector3f>* n,
               std::vector<std::array<int, 3>>* tris, int vertex_base) {
  const int first = vertex_base + static_cast<int>(v->size());
  for (int r = 0; r <= rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2.0 * M_PI * s / segments;
      const Eigen::Vector3f dir(static_cast<float>(std::sin(theta) * std::cos(phi)),
                                static_cast<float>(std::cos(theta)),
                                static_cast<float>(std::sin(theta) * std::sin(phi)));
      v->push_back(centre + radius * dir);
      n->push_back(dir);
    }
  }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = first + r * segments + s;
      const int b = first + r * segments + (s + 1) % segments;
      tris->push_back({a, a + segments, b});
      tris->push_back({b, a + segments, b + segments});
    }
}

// Tapered elliptic tube along +z of the wrist frame, closed at the far end.
void MakeForearm(double length_m, double scale, bool mirror, std::vector<Eigen::Vector3f>* v,
                 std::vector<Eigen::Vector3f>* n, std::vector<std::array<int, 3>>* tris,
                 int vertex_base) {
  constexpr int kSegments = 20;
  constexpr int kRings = 6;
  const double z0 = 0.0, z1 = length_m;
  for (int r = 0; r < kRings; ++r) {
    const double t = static_cast<double>(r) / (kRings - 1);
    const double z = z0 + t * (z1 - z0);
    // Semi-axes grow from the wrist (5 x 3.6 cm) to the forearm (6.6 x 5.2 cm).
    const double ax = scale * (0.0245 + 0.008 * t), ay = scale * (0.0178 + 0.008 * t);
    const double cx = scale * 0.001, cy = scale * -0.0005;
    for (int s = 0; s < kSegments; ++s) {
      const double phi = 2.0 * M_PI * s / kSegments;
      const double x = cx + ax * std::cos(phi), y = cy + ay * std::sin(phi);
      v->emplace_back(static_cast<float>(mirror ? -x : x), static_cast<float>(y), static_cast<float>(z));
      Eigen::Vector3f nn(static_cast<float>(std::cos(phi) / ax), static_cast<float>(std::sin(phi) / ay), 0.0f);
      if (mirror) nn.x() = -nn.x();
      n->push_back(nn.normalized());
    }
  }
  for (int r = 0; r + 1 < kRings; ++r)
    for (int s = 0; s < kSegments; ++s) {
      const int a = vertex_base + r * kSegments + s;
      const int b = vertex_base + r * kSegments + (s + 1) % kSegments;
      tris->push_back({a, b, a + kSegments});
      tris->push_back({b, b + kSegments, a + kSegments});
    }
  const int centre = vertex_base + static_cast<int>(v->size());
  v->emplace_back(static_cast<float>(mirror ? -0.001 * scale : 0.001 * scale), static_cast<float>(-0.0005 * scale),
                  static_cast<float>(z1));
  n->emplace_back(0.0f, 0.0f, 1.0f);
  const int last = vertex_base + (kRings - 1) * kSegments;
  for (int s = 0; s < kSegments; ++s) tris->push_back({centre, last + s, last + (s + 1) % kSegments});
}

// Smooth pseudo-random texture in [0, 1] over a 2D point: a sum of seeded sinusoids.
struct TextureField {
  float fx[4], fy[4], phase[4];
  TextureField(uint64_t seed, float scale) {
    SynthRandom rng(seed);
    for (int k = 0; k < 4; ++k) {
      fx[k] = static_cast<float>(rng.Uniform(-1.0, 1.0)) * scale * (k + 1);
      fy[k] = static_cast<float>(rng.Uniform(-1.0, 1.0)) * scale * (k + 1);
      phase[k] = static_cast<float>(rng.Uniform(0.0, 6.283));
    }
  }
  float operator()(float x, float y) const {
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k) sum += std::sin(fx[k] * x + fy[k] * y + phase[k]) / (k + 1);
    return 0.5f + 0.25f * sum;
  }
};

uint8_t ToByte(float v) { return static_cast<uint8_t>(std::clamp(v, 0.0f, 255.0f)); }

// The cluttered backdrop of the colour views (HandSceneOptions::color_backdrop): a sphere
// about a point behind the anchor, tiled in azimuth and elevation with patches of seeded
// colour and pattern separated by thin dark seams, and a face-coloured ellipse.
class Backdrop {
 public:
  Backdrop(uint64_t seed, const Eigen::Isometry3f& world_from_scene, const Eigen::Vector3f& anchor)
      : seed_(SynthRandom::Mix(seed, 0x62616b64ull)),
        scene_from_world_(world_from_scene.linear().transpose()),
        centre_world_(world_from_scene * (anchor + Eigen::Vector3f(0.0f, 0.0f, 0.3f))),
        texture_(seed + 51, 25.0f) {}

  // Colour (8-bit units, before lighting) seen along the unit ray `direction` from `origin`
  // (both in the world frame).
  void Colour(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float* r, float* g, float* b) const {
    const Eigen::Vector3f oc = origin - centre_world_;
    const float half_b = direction.dot(oc), c = oc.squaredNorm() - kRadius * kRadius;
    const float t = -half_b + std::sqrt(std::max(0.0f, half_b * half_b - c));
    const Eigen::Vector3f q = scene_from_world_ * (oc + t * direction);
    const float azimuth = std::atan2(q.x(), q.z());
    const float elevation = std::asin(std::clamp(q.y() / kRadius, -1.0f, 1.0f));
    const float du = azimuth - 0.35f, dv = elevation + 0.2f;  // the face: up and to the right
    if (du * du / (0.12f * 0.12f) + dv * dv / (0.16f * 0.16f) < 1.0f) {
      const float s = 0.92f + 0.16f * texture_(azimuth, elevation);
      *r = 200 * s;
      *g = 150 * s;
      *b = 120 * s;
      return;
    }
    const float v = elevation / kCell;
    const int row = static_cast<int>(std::floor(v));
    SynthRandom row_rng(SynthRandom::Mix(seed_, static_cast<uint64_t>(row + 1000)));
    const float u = azimuth / kCell + static_cast<float>(row_rng.Uniform());
    const int column = static_cast<int>(std::floor(u));
    const float fu = u - column, fv = v - row;
    if (fu < 0.04f || fv < 0.04f) {  // seams
      *r = *g = *b = 70;
      return;
    }
    SynthRandom rng(SynthRandom::Mix(seed_, static_cast<uint64_t>((row + 1000) * 4096 + column + 1000)));
    static const float kPalette[11][3] = {{160, 110, 70},  {225, 135, 60},  {205, 150, 120}, {215, 200, 175},
                                          {60, 100, 190},  {70, 150, 80},   {120, 120, 125}, {235, 235, 230},
                                          {40, 40, 45},    {190, 50, 50},   {220, 200, 70}};
    // Skin-like patches (wood, orange, face-coloured) are 12 % of the backdrop.
    const double pick = rng.Uniform();
    const int colour = pick < 0.05 ? 0 : pick < 0.09 ? 1 : pick < 0.12 ? 2 : 3 + static_cast<int>((pick - 0.12) / 0.11);
    const float* base = kPalette[std::min(colour, 10)];
    float s = 1.0f;
    switch (rng.Next() % 3) {
      case 0: s = 0.95f + 0.1f * texture_(fu, fv); break;  // flat
      case 1: s = 0.8f + 0.2f * std::sin(60.0f * fv + 6.0f * texture_(azimuth, elevation)); break;  // grain
      default: s = 0.7f + 0.6f * texture_(8.0f * azimuth, 8.0f * elevation); break;  // textured
    }
    *r = base[0] * s;
    *g = base[1] * s;
    *b = base[2] * s;
  }

 private:
  static constexpr float kRadius = 1.2f;  // metres
  static constexpr float kCell = 0.2f;    // radians
  uint64_t seed_;
  Eigen::Matrix3f scene_from_world_;
  Eigen::Vector3f centre_world_;
  TextureField texture_;
};

}  // namespace

Status ParseClutter(const std::string& text, ClutterOptions* clutter) {
  static constexpr const char* kClutterNames = "none, all, or a comma list of wall, table, object, near-box, cup, head";
  ClutterOptions c;
  if (text == "none") {
    *clutter = c;
    return Status::Ok();
  }
  if (text == "all") {
    c.wall = c.table = c.object = true;
    *clutter = c;
    return Status::Ok();
  }
  std::stringstream ss(text);
  std::string item;
  bool any = false;
  while (std::getline(ss, item, ',')) {
    if (item == "wall") c.wall = true;
    else if (item == "table") c.table = true;
    else if (item == "object") c.object = true;
    else if (item == "near-box") c.near_box = true;
    else if (item == "cup") c.cup = true;
    else if (item == "head") c.head = true;
    else
      return Status::Error("unknown clutter '" + item + "' (valid: " + kClutterNames + ")");
    any = true;
  }
  if (!any) return Status::Error(std::string("empty clutter (valid: ") + kClutterNames + ")");
  *clutter = c;
  return Status::Ok();
}

bool HandSceneOptions::IsValid(std::string* error) const {
  if (!(hand_scale >= 0.3 && hand_scale <= 3.0))
    return Invalid(error, "hand_scale must be in [0.3, 3]");
  for (int f = 0; f < kNumFingers; ++f)
    if (!(finger_scales[f] >= 0.5 && finger_scales[f] <= 2.0))
      return Invalid(error, "finger_scales[" + std::to_string(f) + "] must be in [0.5, 2]");
  if (!(forearm_length_m >= 0.02 && forearm_length_m <= 0.6))
    return Invalid(error, "forearm_length_m must be in [0.02, 0.6]");
  if (!anchor_m.allFinite() || !(anchor_m.z() > 0.1))
    return Invalid(error, "anchor_m must be finite with z > 0.1 m");
  if (!(skin_tone <= 1.0)) return Invalid(error, "skin_tone must be <= 1 (0 light .. 1 dark; negative: the seed's tone)");
  return true;
}

SkeletonDefinition RetargetDefinition(const SkeletonDefinition& base, double hand_scale,
                                      const std::array<double, kNumFingers>& finger_scales) {
  SkeletonDefinition out = ScaleDefinition(base, hand_scale);
  for (int b = 1; b < kNumBones; ++b) {
    const int parent = BoneParent(b);
    if (IsPhalanxBone(parent)) out.bones[b].parent_from_bone_translation *= finger_scales[FingerOfBone(b)];
  }
  for (int f = 0; f < kNumFingers; ++f) out.tip_offsets[f] *= finger_scales[f];
  return out;
}

int PartOfBone(int bone) {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone out of range");
  if (bone == 0) return kPartPalm;
  const int finger = FingerOfBone(bone);
  if (finger == 0) return bone <= 2 ? kPartThumbBase : kPartThumbTip;
  const int k = (bone - 4) % 4;  // 0 metacarpal, 1 proximal, 2 intermediate, 3 distal
  if (k == 0) return kPartPalm;
  return k == 1 ? BasePart(finger) : TipPart(finger);
}

Status HandScene::Create(const HandMesh& mesh, const HandSceneOptions& options, HandScene* scene) {
  GH_CHECK(scene != nullptr, "scene output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("hand scene options: " + error);
  const size_t nv = mesh.positions.size();
  if (nv == 0 || mesh.triangles.empty()) return Status::Error("hand mesh has no geometry");
  if (mesh.bones.size() != nv || mesh.weights.size() != nv)
    return Status::Error("hand mesh: skin bones/weights do not match the vertex count");
  if (!mesh.normals.empty() && mesh.normals.size() != nv)
    return Status::Error("hand mesh: normal count does not match the vertex count");
  if (mesh.handedness != Handedness::kRight)
    return Status::Error("hand scene needs the right-hand mesh (left hands are mirrored from it)");

  HandScene s;
  s.options_ = options;
  const SkeletonDefinition right =
      RetargetDefinition(MeshSkeletonDefinition(mesh), options.hand_scale, options.finger_scales);
  const bool mirror = options.handedness == Handedness::kLeft;
  s.skeleton_ = Skeleton(mirror ? MirrorDefinition(right) : right);
  GH_RETURN_IF_ERROR(s.AddSkin(mesh, mirror));
  GH_RETURN_IF_ERROR(s.AddHandTriangles(mesh, mirror));
  const int forearm_base = static_cast<int>(nv);
  if (options.forearm) s.AddForearm(mirror, forearm_base);
  s.AddClutter(forearm_base + static_cast<int>(s.forearm_vertices_.size()));
  if (!options.draw_hand) s.DropHandTriangles();
  *scene = std::move(s);
  return Status::Ok();
}

// Influences: vertex in each bone's rest frame (of the mesh), scaled by the bone's factor,
// then mirrored (S o for the mirrored rest frames).
Status HandScene::AddSkin(const HandMesh& mesh, bool mirror) {
  const size_t nv = mesh.positions.size();
  const Eigen::Vector3f S = mirror ? Eigen::Vector3f(-1, 1, 1) : Eigen::Vector3f(1, 1, 1);
  num_hand_vertices_ = static_cast<int>(nv);
  influence_begin_.assign(nv + 1, 0);
  for (size_t i = 0; i < nv; ++i) {
    influence_begin_[i] = static_cast<int>(influences_.size());
    const Eigen::Vector3d p = mesh.positions[i].cast<double>();
    const Eigen::Vector3d nn =
        mesh.normals.empty() ? Eigen::Vector3d(Eigen::Vector3d::UnitZ()) : Eigen::Vector3d(mesh.normals[i].cast<double>());
    float total = 0.0f;
    for (int k = 0; k < 4; ++k) {
      const float w = mesh.weights[i][k];
      if (!(w > 1e-6f)) continue;
      const int b = mesh.bones[i][k];
      if (b < 0 || b >= kNumBones) return Status::Error("hand mesh: vertex " + std::to_string(i) + " has bone out of range");
      const double factor = options_.hand_scale * (IsPhalanxBone(b) ? options_.finger_scales[FingerOfBone(b)] : 1.0);
      const Eigen::Isometry3d bone_from_mesh = mesh.rest_world_from_bone[b].inverse();
      Influence inf;
      inf.bone = b;
      inf.weight = w;
      inf.offset = (bone_from_mesh * p * factor).cast<float>().cwiseProduct(S);
      inf.normal = (bone_from_mesh.linear() * nn).cast<float>().cwiseProduct(S);
      influences_.push_back(inf);
      total += w;
    }
    if (!(total > 0.0f)) return Status::Error("hand mesh: vertex " + std::to_string(i) + " has no skin weight");
    for (int j = influence_begin_[i]; j < static_cast<int>(influences_.size()); ++j)
      influences_[j].weight /= total;
  }
  influence_begin_[nv] = static_cast<int>(influences_.size());
  return Status::Ok();
}

// Hand triangles and their labels (dominant bone of the three vertices). Triangles of
// the wrist bone beyond the wrist joint (rest z > 0, towards the elbow) are forearm.
Status HandScene::AddHandTriangles(const HandMesh& mesh, bool mirror) {
  const size_t nv = mesh.positions.size();
  num_hand_triangles_ = static_cast<int>(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    std::array<float, kNumBones> sum{};
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= static_cast<int>(nv)) return Status::Error("hand mesh: triangle index out of range");
      for (int j = 0; j < 4; ++j) sum[mesh.bones[t[k]][j]] += mesh.weights[t[k]][j];
    }
    const int bone = static_cast<int>(std::max_element(sum.begin(), sum.end()) - sum.begin());
    int label = PartOfBone(bone);
    const float centroid_z = (mesh.positions[t[0]].z() + mesh.positions[t[1]].z() + mesh.positions[t[2]].z()) / 3.0f;
    if (bone == 0 && centroid_z > 0.0f) label = kPartForearm;
    triangles_.push_back(mirror ? std::array<int, 3>{t[0], t[2], t[1]} : t);
    triangle_labels_.push_back(static_cast<uint8_t>(label));
    triangle_materials_.push_back(kSkin);
  }
  return Status::Ok();
}

void HandScene::AddForearm(bool mirror, int forearm_base) {
  std::vector<std::array<int, 3>> tris;
  MakeForearm(options_.forearm_length_m, options_.hand_scale, mirror, &forearm_vertices_,
              &forearm_normals_, &tris, forearm_base);
  for (const auto& t : tris) {
    triangles_.push_back(mirror ? std::array<int, 3>{t[0], t[2], t[1]} : t);
    triangle_labels_.push_back(kPartForearm);
    triangle_materials_.push_back(kSkin);
  }
}

// Background objects (kPartBackground) after the hand and forearm vertices.
void HandScene::AddClutter(int clutter_base) {
  const Eigen::Vector3f a = options_.anchor_m.cast<float>();
  SynthRandom rng(SynthRandom::Mix(options_.seed, 0x636c7574ull));
  auto add = [&](Material m, auto&& build) {
    std::vector<std::array<int, 3>> tris;
    build(&tris);
    for (const auto& t : tris) {
      triangles_.push_back(t);
      triangle_labels_.push_back(kPartBackground);
      triangle_materials_.push_back(m);
    }
  };
  if (options_.clutter.wall) {
    const float z = a.z() + 0.25f + static_cast<float>(rng.Uniform(0.0, 0.1));
    add(kWall, [&](std::vector<std::array<int, 3>>* tris) {
      AddGrid(Eigen::Vector3f(-2.5f, -2.5f, z), Eigen::Vector3f(5.0f, 0, 0), Eigen::Vector3f(0, 5.0f, 0), 4, 4,
              &clutter_vertices_, &clutter_normals_, tris, clutter_base);
    });
  }
  if (options_.clutter.table) {
    const float y = a.y() + 0.14f + static_cast<float>(rng.Uniform(0.0, 0.04));
    add(kTable, [&](std::vector<std::array<int, 3>>* tris) {
      AddGrid(Eigen::Vector3f(-2.0f, y, 0.1f), Eigen::Vector3f(4.0f, 0, 0), Eigen::Vector3f(0, 0, 2.5f), 8, 8,
              &clutter_vertices_, &clutter_normals_, tris, clutter_base);
    });
  }
  if (options_.clutter.object) {
    const float side = rng.Uniform() < 0.5 ? -1.0f : 1.0f;
    const Eigen::Vector3f box_centre = a + Eigen::Vector3f(side * 0.15f, 0.07f, 0.06f + static_cast<float>(rng.Uniform(0, 0.05)));
    const Eigen::Matrix3f R =
        Eigen::AngleAxisf(static_cast<float>(rng.Uniform(0.0, 1.5)), Eigen::Vector3f::UnitY()).toRotationMatrix() *
        Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitX()).toRotationMatrix();
    add(kBox, [&](std::vector<std::array<int, 3>>* tris) {
      AddBox(box_centre, Eigen::Vector3f::Constant(0.035f), R, &clutter_vertices_, &clutter_normals_, tris, clutter_base);
    });
    const Eigen::Vector3f sphere_centre = a + Eigen::Vector3f(-side * 0.16f, -0.03f, 0.1f);
    add(kSphere, [&](std::vector<std::array<int, 3>>* tris) {
      AddSphere(sphere_centre, 0.04f, 12, 20, &clutter_vertices_, &clutter_normals_, tris,
                clutter_base);
    });
  }
  // The objects below draw their own random numbers (a stream per kind), so adding one
  // leaves the others where they were.
  if (options_.clutter.near_box) {
    SynthRandom r(SynthRandom::Mix(options_.seed, 0x6e626f78ull));
    const float half = 0.05f;
    const float front_z = static_cast<float>(r.Uniform(0.30, 0.34));
    const Eigen::Matrix3f R =
        Eigen::AngleAxisf(static_cast<float>(r.Uniform(-0.5, 0.5)), Eigen::Vector3f::UnitY()).toRotationMatrix();
    // Centre at 85-100 % of the half-image extent at the front depth: the box's far half
    // is outside the image (for the default 320x240 Dexter 1 intrinsics).
    const Eigen::Vector3f centre(front_z * static_cast<float>(r.Uniform(0.60, 0.72)),
                                 front_z * static_cast<float>(r.Uniform(0.44, 0.52)), front_z + half);
    add(kBox, [&](std::vector<std::array<int, 3>>* tris) {
      AddBox(centre, Eigen::Vector3f::Constant(half), R, &clutter_vertices_, &clutter_normals_, tris, clutter_base);
    });
  }
  if (options_.clutter.cup) {
    SynthRandom r(SynthRandom::Mix(options_.seed, 0x63757070ull));
    const float radius = static_cast<float>(r.Uniform(0.035, 0.045));
    const float height = static_cast<float>(r.Uniform(0.10, 0.12));
    const Eigen::Vector3f base = a + Eigen::Vector3f(static_cast<float>(r.Uniform(-0.05, 0.05)),
                                                     0.17f + static_cast<float>(r.Uniform(0.0, 0.03)),
                                                     -static_cast<float>(r.Uniform(0.06, 0.10)));
    add(kCup, [&](std::vector<std::array<int, 3>>* tris) {
      AddCylinder(base, radius, height, 24, &clutter_vertices_, &clutter_normals_, tris, clutter_base);
    });
  }
  if (options_.clutter.head) {
    SynthRandom r(SynthRandom::Mix(options_.seed, 0x68656164ull));
    const float side = r.Uniform() < 0.5 ? -1.0f : 1.0f;
    const float behind = static_cast<float>(r.Uniform(0.25, 0.35));
    const float radius = static_cast<float>(r.Uniform(0.09, 0.10));
    const Eigen::Vector3f head_centre =
        a + Eigen::Vector3f(side * static_cast<float>(r.Uniform(0.14, 0.20)), -0.06f, behind + radius);
    add(kHead, [&](std::vector<std::array<int, 3>>* tris) {
      AddSphere(head_centre, radius, 14, 24, &clutter_vertices_, &clutter_normals_, tris, clutter_base);
    });
    // Torso below the head (the neck gap is left open), a little farther back.
    const Eigen::Vector3f torso_half(0.18f, 0.25f, 0.10f);
    const Eigen::Vector3f torso_centre = head_centre + Eigen::Vector3f(0, radius + 0.03f + torso_half.y(), 0.04f);
    add(kHead, [&](std::vector<std::array<int, 3>>* tris) {
      AddBox(torso_centre, torso_half, Eigen::Matrix3f::Identity(), &clutter_vertices_, &clutter_normals_, tris,
             clutter_base);
    });
  }
}

// Clutter only: drop the hand and forearm triangles (their vertices stay, unused).
void HandScene::DropHandTriangles() {
  size_t first_clutter = 0;
  while (first_clutter < triangle_materials_.size() && triangle_materials_[first_clutter] == kSkin) ++first_clutter;
  triangles_.erase(triangles_.begin(), triangles_.begin() + first_clutter);
  triangle_labels_.erase(triangle_labels_.begin(), triangle_labels_.begin() + first_clutter);
  triangle_materials_.erase(triangle_materials_.begin(), triangle_materials_.begin() + first_clutter);
  num_hand_triangles_ = 0;
}

void HandScene::Pose(const Dofs& dofs, bool with_normals, PosedScene* posed) const {
  posed->world_from_scene = Eigen::Isometry3f::Identity();
  GH_CHECK(posed != nullptr, "posed output is null");
  PoseKinematics kin;
  skeleton_.Compute(dofs, &kin);
  std::array<Eigen::Matrix3f, kNumBones> R;
  std::array<Eigen::Vector3f, kNumBones> t;
  for (int b = 0; b < kNumBones; ++b) {
    R[b] = kin.world_from_bone[b].linear().cast<float>();
    t[b] = kin.world_from_bone[b].translation().cast<float>();
  }
  const size_t total = static_cast<size_t>(num_hand_vertices_) + forearm_vertices_.size() + clutter_vertices_.size();
  posed->vertices.resize(total);
  posed->normals.resize(with_normals ? total : 0);
  for (int i = 0; i < num_hand_vertices_; ++i) {
    Eigen::Vector3f p = Eigen::Vector3f::Zero();
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    for (int j = influence_begin_[i]; j < influence_begin_[i + 1]; ++j) {
      const Influence& inf = influences_[j];
      p += inf.weight * (R[inf.bone] * inf.offset + t[inf.bone]);
      if (with_normals) n += inf.weight * (R[inf.bone] * inf.normal);
    }
    posed->vertices[i] = p;
    if (with_normals) posed->normals[i] = n.normalized();
  }
  size_t k = num_hand_vertices_;
  for (size_t i = 0; i < forearm_vertices_.size(); ++i, ++k) {
    posed->vertices[k] = R[0] * forearm_vertices_[i] + t[0];
    if (with_normals) posed->normals[k] = R[0] * forearm_normals_[i];
  }
  for (size_t i = 0; i < clutter_vertices_.size(); ++i, ++k) {
    posed->vertices[k] = clutter_vertices_[i];
    if (with_normals) posed->normals[k] = clutter_normals_[i];
  }
  posed->joints = ComputeJoints(skeleton_, kin, DefaultJointRadii());
}

void HandScene::Render(const Camera& camera, const PosedScene& posed, const Eigen::Vector3f* light,
                       RenderBuffers* buffers) const {
  GH_CHECK(buffers != nullptr, "buffers output is null");
  const bool shade = light != nullptr;
  if (shade) GH_CHECK(posed.normals.size() == posed.vertices.size(), "shading needs posed normals");
  buffers->raster.Reset(camera.width, camera.height, shade, shade);
  const bool identity = camera.world_from_camera.matrix().isIdentity(1e-12);
  std::vector<Eigen::Vector3f> local;
  const std::vector<Eigen::Vector3f>* vertices = &posed.vertices;
  if (!identity) {
    const Eigen::Isometry3f camera_from_world = camera.world_from_camera.inverse().cast<float>();
    local.resize(posed.vertices.size());
    for (size_t i = 0; i < local.size(); ++i) local[i] = camera_from_world * posed.vertices[i];
    vertices = &local;
  }
  std::vector<float> intensity;
  if (shade) {
    intensity.resize(posed.vertices.size());
    for (size_t i = 0; i < intensity.size(); ++i)
      intensity[i] = 0.3f + 0.7f * std::abs(posed.normals[i].dot(*light));
  }
  RasterMesh mesh;
  mesh.vertices_in_camera = vertices;
  mesh.triangles = &triangles_;
  mesh.triangle_labels = &triangle_labels_;
  mesh.vertex_attribute = shade ? &intensity : nullptr;
  RasterizeMesh(camera, RasterOptions(), mesh, &buffers->raster);
}

void HandScene::RenderColor(const Camera& camera, const PosedScene& posed, ColorImage* image) const {
  RenderColor(camera, posed, ColorLighting(), image);
}

void HandScene::RenderColor(const Camera& camera, const PosedScene& posed, const ColorLighting& lighting,
                            ColorImage* image) const {
  GH_CHECK(image != nullptr, "image output is null");
  // The default light: from above and slightly left of the camera, towards the scene.
  const Eigen::Vector3f light =
      lighting.towards_light.isZero()
          ? (camera.world_from_camera.linear().cast<float>() * Eigen::Vector3f(-0.3f, -0.6f, -1.0f)).normalized()
          : Eigen::Vector3f(lighting.towards_light.cast<float>().normalized());
  RenderBuffers buffers;
  Render(camera, posed, &light, &buffers);
  const RasterTarget& r = buffers.raster;
  *image = ColorImage(camera.width, camera.height);
  const uint64_t seed = options_.seed;
  float skin_r, skin_g, skin_b;
  if (options_.skin_tone < 0.0) {
    SynthRandom tone(SynthRandom::Mix(seed, 0x736b696eull));
    skin_r = static_cast<float>(tone.Uniform(205, 235));
    skin_g = static_cast<float>(tone.Uniform(150, 180));
    skin_b = static_cast<float>(tone.Uniform(120, 150));
  } else {
    const Eigen::Vector3f c = SkinToneColor(options_.skin_tone);
    skin_r = c.x();
    skin_g = c.y();
    skin_b = c.z();
  }
  // Light gains: exactly 1 for the default light, so its images are those of before.
  const float gain_r = static_cast<float>(lighting.intensity * lighting.tint.x());
  const float gain_g = static_cast<float>(lighting.intensity * lighting.tint.y());
  const float gain_b = static_cast<float>(lighting.intensity * lighting.tint.z());
  const Eigen::Isometry3f world_from_camera = camera.world_from_camera.cast<float>();
  const TextureField background1(seed + 11, 0.05f), background2(seed + 12, 0.03f);
  const TextureField wall_texture(seed + 21, 20.0f), table_texture(seed + 31, 8.0f);
  const TextureField skin_texture(seed + 41, 300.0f);
  const Backdrop backdrop(seed, posed.world_from_scene, options_.anchor_m.cast<float>());
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const size_t i = static_cast<size_t>(y) * camera.width + x;
      Rgb& out = image->data[i];
      const float z = r.depth.data[i];
      if (z <= 0.0f) {
        float br, bg, bb;
        if (options_.color_backdrop) {
          const Eigen::Vector3f ray = world_from_camera.linear() *
                                      Eigen::Vector3f(static_cast<float>((x - camera.cx) / camera.fx),
                                                      static_cast<float>((y - camera.cy) / camera.fy), 1.0f);
          backdrop.Colour(world_from_camera.translation(), ray.normalized(), &br, &bg, &bb);
        } else {  // a smooth coloured texture in image space
          const float t1 = background1(static_cast<float>(x), static_cast<float>(y));
          const float t2 = background2(static_cast<float>(x), static_cast<float>(y));
          br = 60 + 120 * t1;
          bg = 70 + 90 * t2;
          bb = 90 + 100 * (1 - t1);
        }
        out = {ToByte(br * gain_r), ToByte(bg * gain_g), ToByte(bb * gain_b)};
        continue;
      }
      const float shade = r.attribute.data[i];
      const int tri = r.triangle.data[i];
      const uint8_t material = tri >= 0 ? triangle_materials_[tri] : static_cast<uint8_t>(kSkin);
      const Eigen::Vector3f pw =
          world_from_camera * Eigen::Vector3f(static_cast<float>((x - camera.cx) * z / camera.fx),
                                              static_cast<float>((y - camera.cy) * z / camera.fy), z);
      float cr, cg, cb;
      switch (material) {
        case kWall: {
          const bool check = (static_cast<int>(std::floor(pw.x() / 0.08f)) + static_cast<int>(std::floor(pw.y() / 0.08f))) & 1;
          const float t = wall_texture(pw.x(), pw.y());
          cr = (check ? 200 : 150) * (0.8f + 0.4f * t);
          cg = (check ? 195 : 160) * (0.8f + 0.4f * t);
          cb = (check ? 170 : 175) * (0.8f + 0.4f * t);
          break;
        }
        case kTable: {
          const float grain = 0.5f + 0.5f * std::sin(pw.x() * 90.0f + 4.0f * table_texture(pw.x(), pw.z()));
          cr = 150 + 50 * grain;
          cg = 100 + 35 * grain;
          cb = 60 + 20 * grain;
          break;
        }
        case kBox: cr = 60; cg = 110; cb = 200; break;
        case kSphere: cr = 210; cg = 70; cb = 60; break;
        case kCup: cr = 235; cg = 235; cb = 225; break;
        case kHead: cr = 170; cg = 120; cb = 95; break;
        default: {
          const float t = skin_texture(pw.x(), pw.y() + pw.z());
          cr = skin_r * (0.96f + 0.08f * t);
          cg = skin_g * (0.96f + 0.08f * t);
          cb = skin_b * (0.96f + 0.08f * t);
        }
      }
      out = {ToByte(cr * shade * gain_r), ToByte(cg * shade * gain_g), ToByte(cb * shade * gain_b)};
    }
}

Eigen::Vector3f SkinToneColor(double tone) {
  static const float kTones[6][3] = {{236, 196, 170}, {224, 172, 138}, {198, 140, 105},
                                     {160, 105, 75},  {115, 75, 52},   {75, 48, 34}};
  const double t = std::clamp(tone, 0.0, 1.0) * 5.0;
  const int k = std::min(4, static_cast<int>(t));
  const float f = static_cast<float>(t - k);
  return Eigen::Vector3f(kTones[k][0], kTones[k][1], kTones[k][2]) * (1.0f - f) +
         Eigen::Vector3f(kTones[k + 1][0], kTones[k + 1][1], kTones[k + 1][2]) * f;
}

bool LightingOptions::IsValid(std::string* error) const {
  if (!(intensity_min > 0 && intensity_min <= intensity_max && intensity_max <= 4))
    return Invalid(error, "lighting: need 0 < intensity_min <= intensity_max <= 4");
  if (!(temperature_min_k >= 2500 && temperature_min_k <= temperature_max_k && temperature_max_k <= 10000))
    return Invalid(error, "lighting: need 2500 <= temperature_min_k <= temperature_max_k <= 10000");
  if (!(period_s > 0 && period_s < 1e6)) return Invalid(error, "lighting: period_s must be positive");
  return true;
}

Eigen::Vector3d ColorTemperatureTint(double kelvin) {
  // sRGB of black-body light (Mitchell Charity's table), every 500 K from 2500 K.
  static const double kTable[][3] = {
      {1.000, 0.624, 0.327}, {1.000, 0.706, 0.420}, {1.000, 0.757, 0.518}, {1.000, 0.802, 0.608},
      {1.000, 0.845, 0.686}, {1.000, 0.882, 0.756}, {1.000, 0.913, 0.820}, {1.000, 0.941, 0.878},
      {0.985, 0.961, 0.990}, {0.948, 0.948, 1.000}, {0.904, 0.925, 1.000}, {0.869, 0.905, 1.000},
      {0.840, 0.888, 1.000}, {0.815, 0.873, 1.000}, {0.794, 0.860, 1.000}, {0.776, 0.849, 1.000}};
  constexpr int kCount = sizeof(kTable) / sizeof(kTable[0]);
  const double t = std::clamp((kelvin - 2500.0) / 500.0, 0.0, kCount - 1.0);
  const int k = std::min(kCount - 2, static_cast<int>(t));
  const double f = t - k;
  Eigen::Vector3d c, white(kTable[8][0], kTable[8][1], kTable[8][2]);
  for (int i = 0; i < 3; ++i) c[i] = (kTable[k][i] * (1 - f) + kTable[k + 1][i] * f) / white[i];
  return c / (0.30 * c.x() + 0.59 * c.y() + 0.11 * c.z());
}

ColorLighting LightingAt(const LightingOptions& o, uint64_t seed, double time_s) {
  SynthRandom rng(SynthRandom::Mix(seed, 0x6c696768ull));
  const double phase_i = rng.Uniform(0, 2 * M_PI), phase_t = rng.Uniform(0, 2 * M_PI),
               phase_d = rng.Uniform(0, 2 * M_PI);
  const double w = 2 * M_PI / o.period_s;
  auto between = [](double lo, double hi, double s) { return lo + (hi - lo) * 0.5 * (1 + s); };
  ColorLighting l;
  l.intensity = between(o.intensity_min, o.intensity_max, std::sin(w * time_s + phase_i));
  l.tint = ColorTemperatureTint(between(o.temperature_min_k, o.temperature_max_k, std::sin(w / 1.7 * time_s + phase_t)));
  // Towards the light: 50 degrees off the axis towards the camera (-z), circling it, kept
  // above the hand (-y) so that the hand's front is lit.
  const double off = 50.0 * M_PI / 180.0, around = w * 0.8 * time_s + phase_d;
  l.towards_light = Eigen::Vector3d(std::sin(off) * std::cos(around), -std::abs(std::sin(off) * std::sin(around)) - 0.2,
                                    -std::cos(off))
                        .normalized();
  return l;
}

}  // namespace gausshand
