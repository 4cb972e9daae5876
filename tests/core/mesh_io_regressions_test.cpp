// Regressions from fuzzing the mesh readers (tests/fuzz): each input that once hung, crashed or
// misbehaved a reader is refused quickly with a clear status.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tensepose/core/mesh_io.h"

namespace tp {
namespace {

using Bytes = std::vector<std::uint8_t>;

Result<LoadedMesh> load_text(const std::string& text, MeshFormat format) {
  return load_mesh_bytes(Bytes(text.begin(), text.end()), format);
}

// Regression: OpenMesh's OFF reader spent minutes on 4 KiB of garbage or on a header whose counts
// the file cannot hold; both are refused before it runs.
TEST(MeshIo, OffWithoutKeywordOrWithImpossibleCountsIsAParseError) {
  const Result<LoadedMesh> no_keyword =
      load_text("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::kOff);
  EXPECT_EQ(no_keyword.error().code(), StatusCode::kParseError);
  const Result<LoadedMesh> huge = load_text("OFF\n900000000 1 0\n0 0 0\n", MeshFormat::kOff);
  EXPECT_EQ(huge.error().code(), StatusCode::kParseError) << huge.error().to_string();
  EXPECT_NE(huge.error().message().find("more than"), std::string::npos);
  const Result<LoadedMesh> variant = load_text(
      "COFF\n3 1 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n3 0 1 2\n", MeshFormat::kOff);
  EXPECT_TRUE(variant.is_ok()) << "COFF is an OFF variant: " << variant.error().to_string();
}

}  // namespace
}  // namespace tp

namespace tp {
namespace {

// Inputs the fuzzers found (tests/fuzz/regressions): OpenMesh aborted on an OBJ face without
// vertices, crashed on a malformed PLY format line, and spun allocating on a garbled OFF face
// count, on OFF counts next to the keyword (it read the next line's numbers as counts and a
// "-9.18" as a corner count of four billion), on a PLY without end_header and on one with
// "end_header" inside a property name; Draco's glTF decoder read the heap past its position
// array for a GLB whose indices name missing vertices; OpenMesh's PLY header reader crashed on
// a property before any element, its OFF reader spun on an n-dimensional "STnOFF" and on
// binary OFF counts and on an OFF whose keyword was not on the first line, and its ASCII PLY
// reader allocated gigabytes for a record with a stray value. Each is now refused (a
// parse error, or unsupported for nOFF and binary OFF) before the library runs, the GLB one naming
// the index.
TEST(MeshIo, FuzzerFindingsAreRefusedCleanly) {
  const std::filesystem::path root = TENSEPOSE_FUZZ_REGRESSIONS;
  int checked = 0;
  for (const char* dir : {"mesh_obj", "mesh_off", "mesh_ply", "mesh_glb"}) {
    if (!std::filesystem::exists(root / dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(root / dir)) {
      std::ifstream file(entry.path(), std::ios::binary);
      const Bytes bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
      const Result<LoadedMesh> r =
          load_mesh_bytes(bytes, *mesh_format_from_name(std::string(dir).substr(5)));
      EXPECT_TRUE(r.error().code() == StatusCode::kParseError ||
                  r.error().code() == StatusCode::kUnsupported)
          << entry.path() << ": " << r.error().to_string();
      ++checked;
    }
  }
  EXPECT_GE(checked, 12);
  const std::filesystem::path glb = root / "mesh_glb" / "crash-1482eed12805.glb";
  std::ifstream file(glb, std::ios::binary);
  const Bytes bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const Result<LoadedMesh> r = load_mesh_bytes(bytes, MeshFormat::kGlb);
  EXPECT_NE(r.error().message().find("glTF mesh 0 primitive 0 has index"), std::string::npos)
      << r.error().to_string();
}

// The DRC finding: Draco's decoder filled the integer position attribute's `normalized` bool
// from a file byte (252), and reading the values through Draco's converter loaded it (undefined
// behaviour, reported by UBSan). Positions are now read straight from the attribute's buffer;
// integer positions, whose meaning depends on that flag, are refused as unsupported.
TEST(MeshIo, DrcWithIntegerPositionsIsUnsupportedWithoutReadingTheNormalizedFlag) {
  const std::filesystem::path drc =
      std::filesystem::path(TENSEPOSE_FUZZ_REGRESSIONS) / "mesh_drc" / "ubsan-ee10e3b675b2.drc";
  std::ifstream file(drc, std::ios::binary);
  const Bytes bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(bytes.empty()) << drc;
  const Result<LoadedMesh> r = load_mesh_bytes(bytes, MeshFormat::kDrc);
  EXPECT_EQ(r.error().code(), StatusCode::kUnsupported) << r.error().to_string();
  EXPECT_NE(r.error().message().find("only float32 and float64 positions"), std::string::npos)
      << r.error().to_string();
}

}  // namespace
}  // namespace tp
