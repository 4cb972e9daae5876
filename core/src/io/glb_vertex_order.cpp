// restore_glb_vertex_order: decoded vertices back in POSITION accessor order, see
// glb_vertex_order.h.
#include "io/glb_vertex_order.h"

#include <algorithm>
#include <array>
#include <map>
#include <numeric>
#include <optional>
#include <vector>

#include "io/glb_accessors.h"
#include "io/glb_container.h"
#include "io/json_reader.h"

namespace tp::detail {
namespace {

// The POSITION accessor of the file's only triangle primitive, when exactly one node places a
// mesh; nullopt otherwise.
std::optional<std::size_t> single_position_accessor(const JsonValue& gltf) {
  const JsonValue* nodes = gltf.find("nodes");
  const JsonValue* meshes = gltf.find("meshes");
  if (nodes == nullptr || meshes == nullptr || meshes->items.size() != 1) return std::nullopt;
  const auto placing = std::count_if(nodes->items.begin(), nodes->items.end(),
                                     [](const JsonValue& n) { return n.find("mesh") != nullptr; });
  const JsonValue* primitives = meshes->items[0].find("primitives");
  if (placing != 1 || primitives == nullptr || primitives->items.size() != 1) return std::nullopt;
  const JsonValue& primitive = primitives->items[0];
  const JsonValue* mode = primitive.find("mode");
  const JsonValue* attributes = primitive.find("attributes");
  const JsonValue* position = attributes == nullptr ? nullptr : attributes->find("POSITION");
  if ((mode != nullptr && mode->integer != 4) || primitive.find("extensions") != nullptr ||
      position == nullptr || !position->integer || *position->integer < 0) {
    return std::nullopt;
  }
  return static_cast<std::size_t>(*position->integer);
}

}  // namespace

void restore_glb_vertex_order(std::span<const std::uint8_t> bytes, PolygonSoup& soup) {
  const Result<GlbChunks> chunks = read_glb_chunks(bytes);
  if (!chunks) return;
  const Result<JsonValue> gltf = read_json(chunks->json);
  if (!gltf) return;
  const std::optional<std::size_t> accessor = single_position_accessor(*gltf);
  if (!accessor) return;
  const Result<std::vector<float>> values = read_float_accessor(*gltf, chunks->bin, *accessor);
  if (!values || values->size() % 3 != 0) return;

  // Accessor element of each position; -1 for a position the accessor repeats.
  std::map<std::array<double, 3>, std::int64_t> element;
  for (std::size_t i = 0; i < values->size() / 3; ++i) {
    const std::array<double, 3> p = {(*values)[3 * i], (*values)[3 * i + 1], (*values)[3 * i + 2]};
    const auto [it, inserted] = element.emplace(p, static_cast<std::int64_t>(i));
    if (!inserted) it->second = -1;
  }
  std::vector<std::int64_t> source(soup.positions.size());
  for (std::size_t v = 0; v < soup.positions.size(); ++v) {
    const auto it = element.find(soup.positions[v]);
    if (it == element.end() || it->second < 0) return;
    source[v] = it->second;
  }
  std::vector<std::size_t> order(soup.positions.size());  // decoded vertices by accessor element
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return source[a] < source[b]; });
  std::vector<std::int64_t> renumbered(order.size());
  std::vector<std::array<double, 3>> positions(order.size());
  for (std::size_t r = 0; r < order.size(); ++r) {
    renumbered[order[r]] = static_cast<std::int64_t>(r);
    positions[r] = soup.positions[order[r]];
  }
  soup.positions = std::move(positions);
  for (std::int64_t& c : soup.corners) c = renumbered[static_cast<std::size_t>(c)];
}

}  // namespace tp::detail
