// Joint placement by a click (STGM.md section 2): midway between the first two faces the ray
// crosses; a single hit puts the joint at the hit; misses and bad rays are clear errors.
#include <gtest/gtest.h>

#include "tensepose/core/picking.h"
#include "tensepose/core/shapes.h"

namespace tp {
namespace {

TEST(Picking, ClickThroughABarPutsTheJointOnItsAxisBetweenEntryAndExit) {
  const GeneratedShape bar = make_bar({.length = 6.0, .radius = 0.5, .rings = 40, .sides = 32});
  // A ray from the side (+z), through the bar at x = 2.3.
  Result<JointPlacement> p = place_joint_from_ray(bar.mesh, {2.3, 0.0, 5.0}, {0, 0, -1});
  ASSERT_TRUE(p.is_ok()) << p.error().to_string();
  EXPECT_EQ(p->hits, 2);
  EXPECT_NE(p->seed_faces[0], p->seed_faces[1]);
  // Midway between entry (z ~ +0.5) and exit (z ~ -0.5): on the axis; the polygonal cross
  // section is within 1 - cos(pi / 32) of the circle, hence the 1e-2 tolerance.
  EXPECT_NEAR(p->position.x(), 2.3, 1e-9);
  EXPECT_NEAR(p->position.y(), 0.0, 1e-9);
  EXPECT_NEAR(p->position.z(), 0.0, 1e-2);
}

TEST(Picking, RayThroughAnEdgeCountsTheCrossingOnce) {
  Mesh quad;
  quad.positions.resize(4, 3);
  quad.positions << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  quad.faces.resize(2, 3);
  quad.faces << 0, 1, 2, 0, 2, 3;
  // Down through the shared diagonal: both triangles are hit at the same point.
  Result<JointPlacement> p = place_joint_from_ray(quad, {0.5, 0.5, 1.0}, {0, 0, -1});
  ASSERT_TRUE(p.is_ok());
  EXPECT_EQ(p->hits, 1);
  EXPECT_EQ(p->seed_faces[1], -1);
  EXPECT_NEAR((p->position - Eigen::Vector3d(0.5, 0.5, 0.0)).norm(), 0.0, 1e-12);
}

TEST(Picking, MissesAndBadRaysAreErrors) {
  const GeneratedShape bar = make_bar();
  EXPECT_EQ(place_joint_from_ray(bar.mesh, {0, 10, 10}, {0, 1, 0}).error().code(),
            StatusCode::kNotFound);
  EXPECT_EQ(place_joint_from_ray(bar.mesh, {0, 0, 5}, {0, 0, 0}).error().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(place_joint_from_ray(bar.mesh, {NAN, 0, 5}, {0, 0, -1}).error().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(place_joint_from_position(bar.mesh, {INFINITY, 0, 0}).error().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(place_joint_from_position(Mesh{}, {0, 0, 0}).error().code(),
            StatusCode::kInvalidArgument);
}

TEST(Picking, PositionInsideGetsTheNearestFaceAndTheFaceAcross) {
  const GeneratedShape bar = make_bar({.rings = 40, .sides = 32});
  Result<JointPlacement> p = place_joint_from_position(bar.mesh, {3.0, 0.2, 0.0});
  ASSERT_TRUE(p.is_ok());
  const NearestFace nearest = nearest_face(bar.mesh, {3.0, 0.2, 0.0});
  EXPECT_EQ(p->seed_faces[0], nearest.face);
  EXPECT_NEAR(nearest.distance, 0.3, 1e-2);  // radius 0.5 minus 0.2, up to the polygonal section
  ASSERT_GE(p->seed_faces[1], 0);
  // The second face is the nearest one on the other side of the joint: its closest point lies
  // below the plane y = 0.2 (the nearest point is at y = 0.5), at most a bar radius away (the
  // faces beside the joint at y just below 0.2 are at ~0.46; the face across at 0.7).
  Mesh second;
  second.positions = bar.mesh.positions;
  second.faces = bar.mesh.faces.row(p->seed_faces[1]);
  const NearestFace across = nearest_face(second, {3.0, 0.2, 0.0});
  EXPECT_LT(across.point.y(), 0.2);
  EXPECT_LT(across.distance, 0.5 + 1e-9);
}

TEST(Picking, PositionNearACapGetsASecondFaceAcrossTheLocalThickness) {
  // A joint 0.25 from the cap of a bar of radius 0.5: the nearest face is on the cap; the
  // second must be on the wall nearby (within the bar's diameter), not on the far cap 5.75
  // away, which a ray along the cap's normal would hit.
  const GeneratedShape bar = make_bar({.rings = 40, .sides = 32});
  Result<JointPlacement> p = place_joint_from_position(bar.mesh, {0.25, 0.0, 0.0});
  ASSERT_TRUE(p.is_ok());
  ASSERT_GE(p->seed_faces[1], 0);
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d v = bar.mesh.positions.row(bar.mesh.faces(p->seed_faces[1], c));
    EXPECT_LT((v - Eigen::Vector3d(0.25, 0.0, 0.0)).norm(), 1.0);
  }
}

}  // namespace
}  // namespace tp
