// Binary frames (README section 6): a 44-byte little-endian header, the joint states of the
// frame, then a Draco point cloud of each vertex's displacement from its rest position, in grid
// steps, in the session's frame order, as the residual of the linear blend the client computes
// from the skin basis (skin_basis.h) and the frame's joint states.
//
// Header: "TPFR" | u16 version | u16 codec | u32 frame | u32 edit seq | u32 vertices |
//         u32 payload | f64 step | u32 joints | u32 joint bytes | u32 skin version.
// Joint section: `joints` records of 60 bytes in the skeleton's joint order: f64 position xyz,
// f64 rotation quaternion xyzw, u32 flags (bit 0: fixed). float64 because these are the solver's
// joint states exactly as GET /pose and the pose documents carry them (JSON doubles): a page that
// sends a joint back as it read it from a frame pins it where the solver put it, not 1e-7 off.
// At 15 joints the section is 900 bytes; joint bytes = 60 * joints lets a reader check the count.
// Payload (codec 4): POINT_CLOUD_SEQUENTIAL_ENCODING (the kd-tree encoder reorders points),
// no prediction scheme, of one 3 x int32 GENERIC attribute. Point k stands for vertex v =
// order[k] (frame_order.h) whose displacement is d_v = round((p - rest) / step) per axis, where
// rest is the vertex as GET /mesh decodes (on the session's fixed QuantizationGrid) and p the
// deformed position clamped to the grid's cube. The point holds d_v minus the prediction of
// section 6.1 (skin_prediction.h): the linear blend of Eqn. 3.8 of the frame's joints with the
// skin basis named by the header's skin version, or 0 when the version is 0 (no weights: the
// server's frames are then the rest mesh, which a zero prediction gives exactly). The decoder
// predicts the same and computes rest + d * step: within step / 2 of p, the grid's max_error.
// Every frame decodes on its own, given the rest mesh and the skin basis it names.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/quantization.h"
#include "tensepose/protocol/skin_basis.h"
#include "tensepose/protocol/types.h"
#include "tensepose/protocol/version.h"

namespace tp::protocol {

inline constexpr std::size_t kFrameHeaderBytes = 44;
inline constexpr std::size_t kFrameJointBytes = 60;
inline constexpr std::uint32_t kFrameJointFixed = 1;  // the only flag a joint record may carry
inline constexpr std::array<std::uint8_t, 4> kFrameMagic = {'T', 'P', 'F', 'R'};
inline constexpr std::uint16_t kCodecDracoSkinPredicted = 4;

struct FrameHeader {
  std::uint16_t version = kProtocolVersion;
  std::uint16_t codec = kCodecDracoSkinPredicted;
  std::uint32_t frame = 0;
  std::uint32_t edit_seq = 0;
  std::uint32_t vertex_count = 0;
  std::uint32_t payload_bytes = 0;
  double step = 0.0;  // the grid step displacements count in, > 0
  std::uint32_t joint_count = 0;
  std::uint32_t joint_bytes = 0;   // kFrameJointBytes * joint_count
  std::uint32_t skin_version = 0;  // SkinBasis::version the payload is predicted with, 0: none
};

// One joint's solved state in a frame; the id is the skeleton's joint at the same index.
struct FrameJoint {
  Vec3 position{};
  Quat rotation = kIdentityRotation;
  bool fixed = false;
};

void write_frame_header(const FrameHeader& header, std::span<std::uint8_t, kFrameHeaderBytes> out);
// Checks the magic, version, codec, a finite positive step, joint bytes = 60 * joints and that
// `frame` is exactly header + joint section + payload long.
Result<FrameHeader> read_frame_header(std::span<const std::uint8_t> frame);

// What encoder and decoder share for a session, fixed at load: the rest positions exactly as GET
// /mesh decodes them (3 * V float32, on the grid) and the frame order (payload point k is vertex
// order[k]).
struct FrameBasis {
  std::vector<float> rest;
  std::vector<std::uint32_t> order;
};

// From the bytes of GET /sessions/{id}/mesh; a mesh without a frame order is a parse error.
Result<FrameBasis> read_frame_basis(std::span<const std::uint8_t> mesh_drc);

// Encodes frames of one session: fixed basis and grid, buffers reused between frames.
// Not thread-safe; one per session, used by one thread at a time.
class FrameEncoder {
 public:
  // speed: Draco encoding speed 0 (smallest) .. 10 (fastest).
  FrameEncoder(const QuantizationGrid& grid, FrameBasis basis, int speed = 5);
  ~FrameEncoder();
  FrameEncoder(FrameEncoder&&) noexcept;
  FrameEncoder& operator=(FrameEncoder&&) noexcept;

  // xyz: 3 * vertex_count coordinates (x0 y0 z0 x1 ...) in vertex order. Coordinates outside the
  // grid are clamped. joints: the solved joint states in the skeleton's order (empty without one).
  // skin: the session's skin basis (null without weights); one of another joint or vertex count
  // than the frame's is not used (the frame names skin version 0).
  std::vector<std::uint8_t> encode(std::uint32_t frame, std::uint32_t edit_seq,
                                   std::span<const double> xyz,
                                   std::span<const FrameJoint> joints = {},
                                   const SkinBasis* skin = nullptr);

  const QuantizationGrid& grid() const;
  std::uint32_t vertex_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DecodedFrame {
  FrameHeader header;
  std::vector<FrameJoint> joints;  // header.joint_count, in the skeleton's order
  std::vector<float> positions;    // 3 * vertex_count, in vertex order
};

// The joint section of a frame whose header read_frame_header accepted: finite positions and
// rotations, no flag but kFrameJointFixed.
Result<std::vector<FrameJoint>> read_frame_joints(std::span<const std::uint8_t> frame,
                                                  const FrameHeader& header);

// Full check: header, joint section, vertex count equal to the basis', a sequential Draco point
// cloud without metadata whose declared point count (read before Draco allocates for it) is
// vertex_count, with one 3 x int32 attribute. A frame naming a skin version needs that
// skin (same version, vertex and joint counts): without it the answer is kConflict, the caller
// fetches GET /skin and decodes again; nothing is decoded against another skin.
Result<DecodedFrame> decode_frame(std::span<const std::uint8_t> frame, const FrameBasis& basis,
                                  const SkinBasis* skin = nullptr);

}  // namespace tp::protocol
