// Frame header and Draco frames of skin-predicted displacements (README section 6).
#include "tensepose/protocol/frame_codec.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "draco_int_payload.h"
#include "frame_residuals.h"
#include "little_endian.h"
#include "skin_prediction.h"
#include "tensepose/common/draco_values.h"
#include "tensepose/protocol/frame_order.h"
#include "tensepose/protocol/mesh_codec.h"

namespace tp::protocol {
namespace {

Error frame_error(std::string message) {
  return Error{ErrorCode::kParseError, std::move(message), ""};
}

// The point count a Draco payload declares, read from its own bytes before Draco allocates for
// it: "DRACO", u8 major, u8 minor, u8 geometry (0: point cloud), u8 method (0: sequential), u16
// flags (0: no metadata; what FrameEncoder writes), then the i32 point count.
// Anything else is not a codec 4 payload.
Result<std::uint32_t> draco_point_count(std::span<const std::uint8_t> payload) {
  constexpr std::size_t kCountAt = 11;
  constexpr std::array<std::uint8_t, 5> kDraco = {'D', 'R', 'A', 'C', 'O'};
  if (payload.size() < kCountAt + 4 || !std::equal(kDraco.begin(), kDraco.end(), payload.begin()) ||
      payload[7] != 0 || payload[8] != 0 || le::get16(&payload[9]) != 0) {
    return frame_error("Draco payload is not a sequential point cloud without metadata");
  }
  return le::get32(&payload[kCountAt]);
}

}  // namespace

void write_frame_header(const FrameHeader& h, std::span<std::uint8_t, kFrameHeaderBytes> out) {
  std::copy(kFrameMagic.begin(), kFrameMagic.end(), out.begin());
  le::put16(&out[4], h.version);
  le::put16(&out[6], h.codec);
  le::put32(&out[8], h.frame);
  le::put32(&out[12], h.edit_seq);
  le::put32(&out[16], h.vertex_count);
  le::put32(&out[20], h.payload_bytes);
  le::put64(&out[24], std::bit_cast<std::uint64_t>(h.step));
  le::put32(&out[32], h.joint_count);
  le::put32(&out[36], h.joint_bytes);
  le::put32(&out[40], h.skin_version);
}

Result<FrameHeader> read_frame_header(std::span<const std::uint8_t> frame) {
  if (frame.size() < kFrameHeaderBytes) return frame_error("frame shorter than its header");
  if (!std::equal(kFrameMagic.begin(), kFrameMagic.end(), frame.begin())) {
    return frame_error("bad frame magic");
  }
  FrameHeader h;
  h.version = le::get16(&frame[4]);
  h.codec = le::get16(&frame[6]);
  h.frame = le::get32(&frame[8]);
  h.edit_seq = le::get32(&frame[12]);
  h.vertex_count = le::get32(&frame[16]);
  h.payload_bytes = le::get32(&frame[20]);
  h.step = std::bit_cast<double>(le::get64(&frame[24]));
  h.joint_count = le::get32(&frame[32]);
  h.joint_bytes = le::get32(&frame[36]);
  h.skin_version = le::get32(&frame[40]);
  if (h.version != kProtocolVersion) {
    return frame_error("frame protocol version " + std::to_string(h.version));
  }
  if (h.codec != kCodecDracoSkinPredicted) return frame_error("unknown frame codec");
  if (!std::isfinite(h.step) || !(h.step > 0.0)) return frame_error("frame step is not positive");
  if (std::uint64_t{h.joint_bytes} != std::uint64_t{kFrameJointBytes} * h.joint_count) {
    return frame_error("frame joint bytes do not match its joint count");
  }
  if (frame.size() != kFrameHeaderBytes + std::size_t{h.joint_bytes} + h.payload_bytes) {
    return frame_error("frame length does not match its joint section and payload lengths");
  }
  return h;
}

Result<std::vector<FrameJoint>> read_frame_joints(std::span<const std::uint8_t> frame,
                                                  const FrameHeader& header) {
  std::vector<FrameJoint> joints(header.joint_count);
  const std::uint8_t* p = frame.data() + kFrameHeaderBytes;
  for (std::size_t j = 0; j < joints.size(); ++j, p += kFrameJointBytes) {
    std::array<double, 7> values{};
    for (std::size_t i = 0; i < values.size(); ++i) {
      values[i] = std::bit_cast<double>(le::get64(p + 8 * i));
      if (!std::isfinite(values[i])) {
        return frame_error("frame joint " + std::to_string(j) + " is not finite");
      }
    }
    const std::uint32_t flags = le::get32(p + 56);
    if ((flags & ~kFrameJointFixed) != 0) {
      return frame_error("frame joint " + std::to_string(j) + " has unknown flags");
    }
    joints[j] = {{values[0], values[1], values[2]},
                 {values[3], values[4], values[5], values[6]},
                 (flags & kFrameJointFixed) != 0};
  }
  return joints;
}

Result<FrameBasis> read_frame_basis(std::span<const std::uint8_t> mesh_drc) {
  auto mesh = decode_draco_mesh(mesh_drc);
  if (!mesh) return mesh.error();
  if (mesh->frame_order.empty() && !mesh->positions.empty()) {
    return frame_error("the mesh has no frame order");
  }
  return FrameBasis{std::move(mesh->positions), std::move(mesh->frame_order)};
}

struct FrameEncoder::Impl {
  Impl(const QuantizationGrid& g, const FrameBasis& basis, int speed)
      : grid(g),
        vertex_count(static_cast<std::uint32_t>(basis.order.size())),
        residuals(basis),
        symbols(3 * std::size_t{vertex_count}),
        payload(vertex_count, speed) {}
  QuantizationGrid grid;
  std::uint32_t vertex_count;
  detail::FrameResiduals residuals;
  std::vector<detail::JointMotion> motions;
  std::vector<std::uint32_t> symbols;  // 3 per point, in frame order
  detail::DracoIntPayload payload;
};

namespace {
const FrameBasis& checked(const FrameBasis& basis) {
  if (basis.rest.size() != 3 * basis.order.size()) {
    throw std::logic_error("frame basis: rest positions and order differ in length");
  }
  return basis;
}
}  // namespace

FrameEncoder::FrameEncoder(const QuantizationGrid& grid, FrameBasis basis, int speed)
    : impl_(std::make_unique<Impl>(grid, checked(basis), speed)) {}

FrameEncoder::~FrameEncoder() = default;
FrameEncoder::FrameEncoder(FrameEncoder&&) noexcept = default;
FrameEncoder& FrameEncoder::operator=(FrameEncoder&&) noexcept = default;

const QuantizationGrid& FrameEncoder::grid() const { return impl_->grid; }
std::uint32_t FrameEncoder::vertex_count() const { return impl_->vertex_count; }

std::vector<std::uint8_t> FrameEncoder::encode(std::uint32_t frame, std::uint32_t edit_seq,
                                               std::span<const double> xyz,
                                               std::span<const FrameJoint> joints,
                                               const SkinBasis* skin) {
  Impl& m = *impl_;
  const double step = m.grid.step();
  std::array<double, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[static_cast<std::size_t>(a)] = m.grid.origin[a];
    hi[static_cast<std::size_t>(a)] = m.grid.origin[a] + m.grid.range;
  }
  if (skin && (skin->origins.size() != joints.size() || skin->vertex_count() != m.vertex_count)) {
    skin = nullptr;
  }
  if (skin) detail::joint_motions(joints, *skin, m.motions);
  m.residuals.use_skin(skin);
  m.residuals.symbols(xyz, m.motions, step, lo, hi, m.symbols);
  m.payload.encode(m.symbols);
  const std::span<const std::uint8_t> prefix = m.payload.prefix(), body = m.payload.body();
  const std::size_t payload_bytes = prefix.size() + body.size();
  FrameHeader header;
  header.frame = frame;
  header.edit_seq = edit_seq;
  header.vertex_count = m.vertex_count;
  header.payload_bytes = static_cast<std::uint32_t>(payload_bytes);
  header.step = step;
  header.joint_count = static_cast<std::uint32_t>(joints.size());
  header.joint_bytes = static_cast<std::uint32_t>(kFrameJointBytes * joints.size());
  header.skin_version = skin ? skin->version : 0;
  std::vector<std::uint8_t> out(kFrameHeaderBytes + header.joint_bytes + payload_bytes);
  write_frame_header(header,
                     std::span<std::uint8_t, kFrameHeaderBytes>(out.data(), kFrameHeaderBytes));
  std::uint8_t* p = out.data() + kFrameHeaderBytes;
  for (const FrameJoint& joint : joints) {
    for (std::size_t a = 0; a < 3; ++a) {
      le::put64(p + 8 * a, std::bit_cast<std::uint64_t>(joint.position[a]));
    }
    for (std::size_t a = 0; a < 4; ++a) {
      le::put64(p + 24 + 8 * a, std::bit_cast<std::uint64_t>(joint.rotation[a]));
    }
    le::put32(p + 56, joint.fixed ? kFrameJointFixed : 0);
    p += kFrameJointBytes;
  }
  std::copy(body.begin(), body.end(), std::copy(prefix.begin(), prefix.end(), p));
  return out;
}

Result<DecodedFrame> decode_frame(std::span<const std::uint8_t> frame, const FrameBasis& basis,
                                  const SkinBasis* skin) {
  auto header = read_frame_header(frame);
  if (!header) return header.error();
  if (header->vertex_count != basis.order.size() ||
      basis.rest.size() != 3 * std::size_t{header->vertex_count}) {
    return frame_error("frame vertex count differs from the session's");
  }
  auto joints = read_frame_joints(frame, header.value());
  if (!joints) return joints.error();
  if (header->skin_version == 0) {
    skin = nullptr;
  } else if (!skin || skin->version != header->skin_version) {
    return Error{
        ErrorCode::kConflict,
        "frame needs skin version " + std::to_string(header->skin_version) + " (GET /skin)", ""};
  } else if (skin->vertex_count() != header->vertex_count ||
             skin->origins.size() != header->joint_count) {
    return frame_error("frame joint or vertex count differs from its skin's");
  }
  const auto payload = frame.subspan(kFrameHeaderBytes + header->joint_bytes);
  auto points = draco_point_count(payload);
  if (!points) return points.error();
  if (points.value() != header->vertex_count) {  // checked before Draco allocates that many
    return frame_error("Draco payload declares " + std::to_string(points.value()) +
                       " points, the frame " + std::to_string(header->vertex_count));
  }
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(payload.data()), payload.size());
  draco::Decoder decoder;
  auto cloud = decoder.DecodePointCloudFromBuffer(&buffer);
  if (!cloud.ok()) return frame_error("bad Draco payload: " + cloud.status().error_msg_string());
  if (cloud.value()->num_points() != header->vertex_count || cloud.value()->num_attributes() != 1) {
    return frame_error("Draco payload is not one attribute of vertex count points");
  }
  auto steps = common::read_int32_values(*cloud.value(), *cloud.value()->attribute(0), 3);
  if (!steps) return frame_error("Draco payload has no 3 x int32 displacements");
  DecodedFrame out{header.value(), std::move(joints.value()),
                   std::vector<float>(basis.rest.size())};
  std::vector<detail::JointMotion> motions;
  if (skin) detail::joint_motions(out.joints, *skin, motions);
  for (std::size_t k = 0; k < basis.order.size(); ++k) {
    const std::size_t v = basis.order[k];
    const detail::Steps predicted =
        skin ? detail::predict_displacement(*skin, motions, &basis.rest[3 * v], v, header->step)
             : detail::Steps{};
    for (std::size_t a = 0; a < 3; ++a) {
      const std::int64_t d = predicted[a] + (*steps)[3 * k + a];  // int64: no overflow
      out.positions[3 * v + a] = static_cast<float>(static_cast<double>(basis.rest[3 * v + a]) +
                                                    static_cast<double>(d) * header->step);
    }
  }
  return out;
}

}  // namespace tp::protocol
