// The frame encoder's bytes against a straightforward evaluation of protocol/README.md section 6
// written here from the text: per point in frame order the displacement in grid steps minus the
// prediction of section 6.1 (its operations one at a time, in its order), coded by Draco's own
// encoder (a sequential point cloud of one 3 x int32 attribute, no prediction scheme), after the
// 44-byte header and the joint records. The encoder lays the skin out in frame order and writes
// Draco's payload from symbols; any rounding or byte that differs from this reference fails.
// Meshes: the hand with its TGF skeleton and weights (../shared/meshes) and the 10k bar, each
// over many random poses, with the skin dropped, restored and replaced in between.
#include <draco/compression/encode.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "service.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/tgf.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/mesh_codec.h"

namespace tp::server {
namespace {

using protocol::FrameBasis;
using protocol::FrameJoint;
using protocol::QuantizationGrid;
using protocol::SkinBasis;

// Section 6.1: the rotation matrix of a joint record's quaternion, entries as written there.
using Rotation = std::array<std::array<double, 3>, 3>;
Rotation rotation(const protocol::Quat& q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
           {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
           {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
}

// Section 6.1: t of vertex v with rest (X, Y, Z) on axis a, the prediction before rounding.
double prediction_steps(const SkinBasis& skin, std::uint32_t v, std::span<const FrameJoint> joints,
                        const double rest[3], double step, std::size_t a) {
  double s = 0.0;
  for (std::uint32_t e = skin.offsets[v]; e < skin.offsets[v + 1]; ++e) {
    const FrameJoint& j = joints[skin.joint[e]];
    const Rotation R = rotation(j.rotation);
    const protocol::Vec3& c = skin.origins[skin.joint[e]];
    const double dx = rest[0] - c[0], dy = rest[1] - c[1], dz = rest[2] - c[2];
    const double m = j.position[a] + ((R[a][0] * dx + R[a][1] * dy) + R[a][2] * dz);
    s = s + static_cast<double>(skin.weight[e]) * m;
  }
  return (s / 65535 - rest[a]) / step;
}

// Section 6.1: the predicted displacement of vertex v, per axis (0 without skin entries).
std::array<std::int64_t, 3> predicted(const SkinBasis& skin, std::uint32_t v,
                                      std::span<const FrameJoint> joints, const double rest[3],
                                      double step) {
  std::array<std::int64_t, 3> pred{0, 0, 0};
  if (skin.offsets[v] == skin.offsets[v + 1]) return pred;
  for (std::size_t a = 0; a < 3; ++a) {
    const double t = prediction_steps(skin, v, joints, rest, step, a);
    pred[a] = std::isnan(t) || std::abs(t) >= 1073741824.0
                  ? 0
                  : static_cast<std::int64_t>(std::floor(t + 0.5));
  }
  return pred;
}

// Section 6: the whole frame, header, joint records and Draco payload.
std::vector<std::uint8_t> reference_frame(std::uint32_t frame, const QuantizationGrid& grid,
                                          const FrameBasis& basis, std::span<const double> xyz,
                                          std::span<const FrameJoint> joints, const SkinBasis* skin,
                                          int speed) {
  const double step = grid.step();
  const auto points = static_cast<std::uint32_t>(basis.order.size());
  draco::PointCloud cloud;
  cloud.set_num_points(points);
  draco::GeometryAttribute attribute;
  attribute.Init(draco::GeometryAttribute::GENERIC, nullptr, 3, draco::DT_INT32, false, 12, 0);
  draco::PointAttribute& values = *cloud.attribute(cloud.AddAttribute(attribute, true, points));
  for (std::uint32_t k = 0; k < points; ++k) {
    const std::uint32_t v = basis.order[k];
    const double rest[3] = {basis.rest[3 * v], basis.rest[3 * v + 1], basis.rest[3 * v + 2]};
    const auto pred =
        skin ? predicted(*skin, v, joints, rest, step) : std::array<std::int64_t, 3>{};
    std::int32_t residual[3];
    for (std::size_t a = 0; a < 3; ++a) {
      const double p = std::clamp(xyz[3 * v + a], grid.origin[a], grid.origin[a] + grid.range);
      const auto d = static_cast<std::int64_t>(std::floor((p - rest[a]) / step + 0.5));
      residual[a] = static_cast<std::int32_t>(d - pred[a]);
    }
    values.SetAttributeValue(draco::AttributeValueIndex(k), residual);
  }
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
  encoder.SetAttributePredictionScheme(draco::GeometryAttribute::GENERIC, draco::PREDICTION_NONE);
  encoder.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer payload;
  EXPECT_TRUE(encoder.EncodePointCloudToBuffer(cloud, &payload).ok());

  protocol::FrameHeader header;
  header.frame = frame;
  header.edit_seq = frame;
  header.vertex_count = points;
  header.payload_bytes = static_cast<std::uint32_t>(payload.size());
  header.step = step;
  header.joint_count = static_cast<std::uint32_t>(joints.size());
  header.joint_bytes = static_cast<std::uint32_t>(60 * joints.size());
  header.skin_version = skin ? skin->version : 0;
  std::vector<std::uint8_t> out(44);
  protocol::write_frame_header(header, std::span<std::uint8_t, 44>(out.data(), 44));
  auto put = [&out](std::uint64_t value, int bytes) {
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
  };
  for (const FrameJoint& j : joints) {
    for (double value : j.position) put(std::bit_cast<std::uint64_t>(value), 8);
    for (double value : j.rotation) put(std::bit_cast<std::uint64_t>(value), 8);
    put(j.fixed ? 1 : 0, 4);
  }
  out.insert(out.end(), payload.data(), payload.data() + payload.size());
  return out;
}

struct Served {
  std::unique_ptr<Service> service;
  std::shared_ptr<Session> session;
  QuantizationGrid grid;
  FrameBasis basis;
  SkinBasis skin;
};

Served serve(Metrics& metrics, const std::vector<std::uint8_t>& bytes, MeshFormat format,
             const Skeleton& skeleton) {
  ServiceOptions options;
  options.workers = 1;
  Served s;
  s.service = std::make_unique<Service>(options, metrics);
  auto created = s.service->create_from_bytes(bytes, format);
  EXPECT_TRUE(created.is_ok()) << created.error().message;
  if (!created) return s;
  s.session = created.value();
  EXPECT_TRUE(s.session->set_skeleton(bridge::to_doc(skeleton, 1.0, 1.5)).is_ok());
  EXPECT_TRUE(s.session->compute_weights({}).is_ok());
  s.grid = s.session->grid();
  s.basis = protocol::read_frame_basis(*s.session->mesh_draco()).value();
  s.skin = protocol::read_skin_basis(s.session->skin()->bytes).value();
  return s;
}

// A bar of rings x sides vertices (make_bar) served with its straight skeleton and weights.
Served served_bar(Metrics& metrics, int rings, int sides) {
  BarOptions options;
  options.rings = rings;
  options.sides = sides;
  const GeneratedShape bar = make_bar(options);
  const std::vector<std::uint8_t> bytes = protocol::encode_draco_mesh(
      {bar.mesh.positions.data(), static_cast<std::size_t>(bar.mesh.positions.size())},
      {bar.mesh.faces.data(), static_cast<std::size_t>(bar.mesh.faces.size())}, nullptr);
  return serve(metrics, bytes, MeshFormat::kDrc, bar.skeleton);
}

// Moves the joint of v's largest weight along axis a so that v's blend lands within an ulp of a
// half grid step, where a prediction evaluated otherwise rounds to the other integer in a good
// part of the cases (multiplying by 1 / step instead of dividing fails at the first frame, on
// both meshes; multiplying by 1 / 65535 gives the same integers on these frames).
void on_a_half_step(const SkinBasis& skin, std::uint32_t v, std::size_t a,
                    std::vector<FrameJoint>& joints, const FrameBasis& basis, double step) {
  const double rest[3] = {basis.rest[3 * v], basis.rest[3 * v + 1], basis.rest[3 * v + 2]};
  const std::uint32_t first = skin.offsets[v];
  FrameJoint& lead = joints[skin.joint[first]];
  const auto pred = predicted(skin, v, joints, rest, step);
  // The blend is linear in the lead's position: s(p) = s(0) + W p, so p = (target 65535 - s(0)) /
  // W.
  lead.position[a] = 0.0;
  double others = 0.0;
  for (std::uint32_t e = first; e < skin.offsets[v + 1]; ++e) {
    const FrameJoint& j = joints[skin.joint[e]];
    const Rotation R = rotation(j.rotation);
    const protocol::Vec3& c = skin.origins[skin.joint[e]];
    const double d[3] = {rest[0] - c[0], rest[1] - c[1], rest[2] - c[2]};
    others += skin.weight[e] * (j.position[a] + R[a][0] * d[0] + R[a][1] * d[1] + R[a][2] * d[2]);
  }
  const double target = rest[a] + (static_cast<double>(pred[a]) + 0.5) * step;
  lead.position[a] = (target * 65535 - others) / skin.weight[first];
  // Then one ulp of the position at a time to where the rounding changes (t grows with it): the
  // blend is then within about an ulp of the half step.
  auto rounded = [&] { return std::floor(prediction_steps(skin, v, joints, rest, step, a) + 0.5); };
  const double was = rounded();
  const double toward = was > static_cast<double>(pred[a]) ? -1e300 : 1e300;
  for (int i = 0; i < 4096 && rounded() == was; ++i) {
    lead.position[a] = std::nextafter(lead.position[a], toward);
  }
}

// Random poses: joints moved up to 0.3 and turned anywhere; each vertex at its blend under
// those joints (the rest turned by its largest weight's joint) plus up to 3 grid steps of noise,
// one in fifty far outside the grid (clamped), every eleventh frame a joint far away (its
// vertices predict 0). Frame f is encoded with the skin, then every fifth without it, every seventh
// with a changed skin in the same object (another version).
void expect_reference_bytes(Served& s, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const std::size_t n = s.basis.order.size();
  const double step = s.grid.step();
  protocol::FrameEncoder encoder(s.grid, s.basis);
  SkinBasis skin = s.skin;
  std::vector<double> xyz(3 * n);
  std::vector<FrameJoint> joints(skin.origins.size());
  // Vertices by the joint of their largest weight, those of that joint alone where there are
  // any: moving another joint then leaves their blend where on_a_half_step put it.
  std::vector<std::vector<std::uint32_t>> led(joints.size()), alone(joints.size());
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::uint32_t entries = skin.offsets[v + 1] - skin.offsets[v];
    if (entries > 0) led[skin.joint[skin.offsets[v]]].push_back(v);
    if (entries == 1) alone[skin.joint[skin.offsets[v]]].push_back(v);
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (!alone[j].empty()) led[j] = alone[j];
  }
  for (int f = 0; f < frames; ++f) {
    if (f % 7 == 6) {  // swap two weights of a row: a different skin of the same shape
      for (std::size_t v = static_cast<std::size_t>(f); v < n; ++v) {
        if (skin.offsets[v + 1] - skin.offsets[v] < 2) continue;
        std::swap(skin.weight[skin.offsets[v]], skin.weight[skin.offsets[v] + 1]);
        break;
      }
      ++skin.version;
    }
    for (std::size_t j = 0; j < joints.size(); ++j) {
      protocol::Quat q{unit(rng), unit(rng), unit(rng), unit(rng)};
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (double& c : q) c /= norm;
      joints[j].rotation = q;
      for (std::size_t a = 0; a < 3; ++a)
        joints[j].position[a] = skin.origins[j][a] + 0.3 * unit(rng);
      joints[j].fixed = j % 3 == 0;
    }
    for (std::size_t j = 0; j < joints.size(); ++j) {
      for (std::size_t a = 0; a < 3 && !led[j].empty(); ++a) {
        on_a_half_step(skin, led[j][rng() % led[j].size()], a, joints, s.basis, step);
      }
    }
    if (f % 11 == 10) joints[0].position = {1e15, -1e15, 1e15};  // predictions beyond 2^30 steps
    for (std::size_t v = 0; v < n; ++v) {
      const double rest[3] = {s.basis.rest[3 * v], s.basis.rest[3 * v + 1],
                              s.basis.rest[3 * v + 2]};
      const auto pred = predicted(skin, static_cast<std::uint32_t>(v), joints, rest, step);
      for (std::size_t a = 0; a < 3; ++a) {
        // A displacement within rounding of a half step, or anywhere within 3 steps.
        const double steps = rng() % 20 == 0 ? std::floor(3.0 * unit(rng)) + 0.5 : 3.0 * unit(rng);
        xyz[3 * v + a] = rest[a] + (static_cast<double>(pred[a]) + steps) * step;
        if (rng() % 50 == 0) xyz[3 * v + a] = 1e3 * unit(rng);
      }
    }
    const SkinBasis* used = f % 5 == 4 ? nullptr : &skin;
    const auto frame = static_cast<std::uint32_t>(f);
    ASSERT_EQ(encoder.encode(frame, frame, xyz, joints, used),
              reference_frame(frame, s.grid, s.basis, xyz, joints, used, 5))
        << "frame " << f << (used ? " with" : " without") << " the skin";
  }
}

TEST(FrameBytes, HandFramesEqualTheReferenceEvaluationByteForByte) {
  const std::filesystem::path dir = TENSEPOSE_SHARED_MESHES;
  std::ifstream in(dir / "hand_surface.obj", std::ios::binary);
  auto tgf = load_tgf_file((dir / "hand.tgf").string());
  if (!in || !tgf.is_ok()) GTEST_SKIP() << "needs ../shared/meshes/hand_surface.obj, hand.tgf";
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  Metrics metrics;
  Served s = serve(metrics, bytes, MeshFormat::kObj, tgf.value());
  ASSERT_NE(s.session, nullptr);
  expect_reference_bytes(s, 60, 1);
}

TEST(FrameBytes, BarFramesEqualTheReferenceEvaluationByteForByte) {
  Metrics metrics;
  Served s = served_bar(metrics, 100, 100);
  ASSERT_NE(s.session, nullptr);
  expect_reference_bytes(s, 150, 2);
}

// The payload is written from symbols with Draco's header; at every speed Draco's encoder writes
// the same bytes, and an empty frame too.
TEST(FrameBytes, EverySpeedAndAnEmptyMeshEqualDracosOwnEncoding) {
  Metrics metrics;
  Served s = served_bar(metrics, 20, 12);
  ASSERT_NE(s.session, nullptr);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> xyz(s.basis.rest.begin(), s.basis.rest.end());
  for (double& c : xyz) c += 0.05 * unit(rng);
  const std::vector<FrameJoint> joints(s.skin.origins.size());
  for (int speed = 0; speed <= 10; ++speed) {
    protocol::FrameEncoder encoder(s.grid, s.basis, speed);
    EXPECT_EQ(encoder.encode(1, 1, xyz, joints, &s.skin),
              reference_frame(1, s.grid, s.basis, xyz, joints, &s.skin, speed))
        << "speed " << speed;
  }
  protocol::FrameEncoder empty(s.grid, FrameBasis{});
  EXPECT_EQ(empty.encode(2, 2, {}), reference_frame(2, s.grid, FrameBasis{}, {}, {}, nullptr, 5));
}

}  // namespace
}  // namespace tp::server
