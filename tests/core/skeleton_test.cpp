// Skeleton structure: branches, validation errors, TGF files, and the deformer's refusal of
// skeletons that do not fit the mesh. Every error is a clear Status, never a crash.
#include <gtest/gtest.h>

#include <filesystem>

#include "tensepose/core/deformer.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/tgf.h"

namespace tp {
namespace {

Joint joint(const char* name, Eigen::Vector3d p) {
  Joint j;
  j.name = name;
  j.rest_position = p;
  return j;
}

// A "Y": a chain a-b-c with a branch b-d-e, plus a separate triangle loop x-y-z.
Skeleton y_and_loop() {
  Skeleton s;
  s.joints = {joint("a", {0, 0, 0}), joint("b", {1, 0, 0}),  joint("c", {2, 0, 0}),
              joint("d", {1, 1, 0}), joint("e", {1, 2, 0}),  joint("x", {5, 0, 0}),
              joint("y", {6, 0, 0}), joint("z", {5.5, 1, 0})};
  s.segments = {{0, 1}, {1, 2}, {1, 3}, {3, 4}, {5, 6}, {6, 7}, {7, 5}};
  return s;
}

TEST(Skeleton, BranchesAreMaximalChainsBetweenEndsAndJunctions) {
  const std::vector<Branch> b = branches(y_and_loop());
  ASSERT_EQ(b.size(), 4u);  // a-b, b-c, b-d-e, and the loop
  std::size_t joints_in_chains = 0;
  bool found_bde = false, found_loop = false;
  for (const Branch& branch : b) {
    joints_in_chains += branch.joints.size();
    if (branch.joints == std::vector<std::int32_t>{1, 3, 4} ||
        branch.joints == std::vector<std::int32_t>{4, 3, 1}) {
      found_bde = true;
    }
    if (branch.joints.size() == 4 && branch.joints.front() == branch.joints.back())
      found_loop = true;
  }
  EXPECT_TRUE(found_bde) << "the branch b-d-e runs from the junction to the end";
  EXPECT_TRUE(found_loop) << "a cycle of degree-2 joints is one branch closing on itself";
  EXPECT_EQ(joints_in_chains, 2u + 2u + 3u + 4u);
}

TEST(Skeleton, ValidSkeletonPassesValidation) {
  EXPECT_TRUE(validate_skeleton(y_and_loop()).is_ok());
}

TEST(Skeleton, EveryStructuralErrorIsRefusedWithAClearMessage) {
  struct Case {
    const char* what;
    std::function<void(Skeleton&)> damage;
    const char* message_part;
  };
  const std::vector<Case> cases = {
      {"duplicate id", [](Skeleton& s) { s.joints[1].name = "a"; }, "duplicate joint id"},
      {"empty id", [](Skeleton& s) { s.joints[0].name.clear(); }, "empty id"},
      {"nan position", [](Skeleton& s) { s.joints[2].rest_position.x() = NAN; }, "not finite"},
      {"alpha zero", [](Skeleton& s) { s.joints[0].alpha = 0; }, "alpha"},
      {"beta negative", [](Skeleton& s) { s.joints[0].beta = -1; }, "beta"},
      {"unknown joint",
       [](Skeleton& s) {
         s.segments.push_back({0, 42});
       },
       "does not exist"},
      {"self link",
       [](Skeleton& s) {
         s.segments.push_back({2, 2});
       },
       "to itself"},
      {"duplicate segment",
       [](Skeleton& s) {
         s.segments.push_back({1, 0});
       },
       "duplicates"},
      {"zero length", [](Skeleton& s) { s.joints[2].rest_position = s.joints[1].rest_position; },
       "zero length"},
  };
  for (const Case& c : cases) {
    Skeleton s = y_and_loop();
    c.damage(s);
    const Status status = validate_skeleton(s);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.what;
    EXPECT_NE(status.message().find(c.message_part), std::string::npos)
        << c.what << ": " << status.message();
  }
}

TEST(Skeleton, DeformerRefusesJointsFarOutsideTheMeshAndBadSeedFaces) {
  GeneratedShape bar = make_bar();
  auto mesh = std::make_shared<const Mesh>(bar.mesh);
  auto topology = std::make_shared<const MeshTopology>(build_topology(*mesh));
  Skeleton far = bar.skeleton;
  far.joints[2].rest_position = {3.0, 40.0, 0.0};  // the bar is 6 long, 1 wide
  Result<Deformer> d = Deformer::create(mesh, topology, far);
  EXPECT_EQ(d.error().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(d.error().message().find("far outside"), std::string::npos) << d.error().message();

  Skeleton bad_seed = bar.skeleton;
  bad_seed.joints[0].seed_faces = {static_cast<std::int32_t>(mesh->num_faces()), -1};
  EXPECT_EQ(Deformer::create(mesh, topology, bad_seed).error().code(),
            StatusCode::kInvalidArgument);

  EXPECT_EQ(Deformer::create(mesh, topology, Skeleton{}).error().code(),
            StatusCode::kInvalidArgument);
  DeformerOptions few;
  few.max_joints = 3;
  EXPECT_EQ(Deformer::create(mesh, topology, bar.skeleton, few).error().code(),
            StatusCode::kLimitExceeded);
}

TEST(Skeleton, DeformerFillsSeedFacesForJointsGivenByPosition) {
  GeneratedShape bar = make_bar();
  auto mesh = std::make_shared<const Mesh>(bar.mesh);
  Result<Deformer> d = Deformer::create(
      mesh, std::make_shared<const MeshTopology>(build_topology(*mesh)), bar.skeleton);
  ASSERT_TRUE(d.is_ok());
  for (const Joint& j : d->skeleton().joints) {
    EXPECT_GE(j.seed_faces[0], 0) << j.name;
    EXPECT_GE(j.seed_faces[1], 0) << j.name << ": the bar is closed, the inward ray must hit";
    EXPECT_NE(j.seed_faces[0], j.seed_faces[1]);
  }
}

TEST(Skeleton, PoseValidationRefusesBadTargets) {
  const Skeleton s = y_and_loop();
  Pose pose = Pose::all_free(s);
  EXPECT_TRUE(validate_pose(pose, s).is_ok());
  pose.targets[0] = JointTarget{{NAN, 0, 0}, Eigen::Quaterniond::Identity()};
  EXPECT_EQ(validate_pose(pose, s).code(), StatusCode::kInvalidArgument);
  pose.targets[0] = JointTarget{{0, 0, 0}, Eigen::Quaterniond(2, 0, 0, 0)};
  EXPECT_NE(validate_pose(pose, s).message().find("unit quaternion"), std::string::npos);
  pose.targets.pop_back();
  EXPECT_EQ(validate_pose(pose, s).code(), StatusCode::kInvalidArgument);
}

TEST(Tgf, ReadsJointsAndBonesWithTheClosingMarker) {
  Result<Skeleton> s = parse_tgf("1 0 0 0 9 9\n2 1 0 0\n3 2 0.5 0\n#\n1 2 0\n2 3\n#\n");
  ASSERT_TRUE(s.is_ok()) << s.error().to_string();
  EXPECT_EQ(s->joints.size(), 3u);
  EXPECT_EQ(s->joints[2].name, "j3");
  EXPECT_EQ(s->segments.size(), 2u);
  EXPECT_EQ(s->segments[1].a, 1);
  EXPECT_EQ(s->segments[1].b, 2);
}

TEST(Tgf, MalformedFilesAreParseErrors) {
  EXPECT_EQ(parse_tgf("").error().code(), StatusCode::kParseError);
  EXPECT_EQ(parse_tgf("1 0 0\n").error().code(), StatusCode::kParseError);    // 2 coordinates
  EXPECT_EQ(parse_tgf("2 0 0 0\n").error().code(), StatusCode::kParseError);  // starts at 2
  EXPECT_EQ(parse_tgf("1 0 0 0\n#\n1 5\n").error().code(),
            StatusCode::kParseError);  // bone to nowhere
  EXPECT_EQ(parse_tgf("1 0 0 0\n#\nx y\n").error().code(), StatusCode::kParseError);
  EXPECT_EQ(parse_tgf("1 0 0 0\n2 0 0 0\n#\n1 2\n").error().code(),
            StatusCode::kInvalidArgument);  // zero length
  EXPECT_EQ(load_tgf_file("/nonexistent.tgf").error().code(), StatusCode::kNotFound);
}

TEST(Tgf, ReadsTheSharedArmSkeleton) {
  const std::filesystem::path path = std::filesystem::path(TENSEPOSE_SHARED_MESHES) / "arm.tgf";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  Result<Skeleton> s = load_tgf_file(path.string());
  ASSERT_TRUE(s.is_ok()) << s.error().to_string();
  EXPECT_EQ(s->joints.size(), 5u);  // MANIFEST.md: 5 joints / 4 bones
  EXPECT_EQ(s->segments.size(), 4u);
}

}  // namespace
}  // namespace tp
