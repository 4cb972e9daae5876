// Pose edits and the STGM state through the service (issue 10; protocol/README.md 3.2): the
// creature repro (a large pull of the head, then its release) leaves the neck and head at rest;
// undo and redo through `save` / `restore` give back the exact joint states of that point of
// the history; `reset` returns the whole structure to rest with nothing pinned.
#include <gtest/gtest.h>

#include <chrono>

#include "service.h"

namespace tp::server {
namespace {

using namespace std::chrono_literals;

ServiceOptions options() {
  ServiceOptions o;
  o.workers = 2;
  return o;
}

protocol::JointPoseDoc fixed_at(const std::string& id, protocol::Vec3 p) {
  return {id, true, p, protocol::Quat{0, 0, 0, 1}};
}

FramePtr edit_and_wait(Session& session, const protocol::PoseDoc& doc) {
  auto ticket = session.apply_edit(doc, std::nullopt);
  EXPECT_TRUE(ticket.is_ok()) << (ticket ? "" : ticket.error().message);
  return ticket ? session.wait_for_frame(ticket.value(), 30s) : nullptr;
}

const protocol::JointStateDoc& joint(const FramePtr& frame, const std::string& id) {
  for (const auto& j : frame->joints)
    if (j.id == id) return j;
  throw std::runtime_error("no joint " + id);
}

double distance(const protocol::Vec3& a, const protocol::Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// Rest positions of the creature sample (shapes.cpp, y up).
const protocol::Vec3 kChest{0.8, 0, 0}, kNeck{1.3, 0.4, 0}, kHead{1.8, 0.68, 0};

// The two edits of the issue: pelvis, chest and head pinned with the head pulled far out, then
// the head freed.
struct Repro {
  protocol::PoseDoc pull, release;
  Repro() {
    pull.joints = {fixed_at("pelvis", {-0.8, 0, 0}), fixed_at("chest", kChest),
                   fixed_at("head", {2.296, -1.146, 0.382})};
    release = pull;
    release.joints[2] = {"head", false, std::nullopt, std::nullopt};
  }
};

class StgmHistoryTest : public ::testing::Test {
 protected:
  Metrics metrics;
  Service service{options(), metrics};
  std::shared_ptr<Session> session = service.create_from_sample("creature").value();
};

TEST_F(StgmHistoryTest, ReleasedHeadHangsFromTheChestAtItsRestShape) {
  const Repro r;
  ASSERT_NE(edit_and_wait(*session, r.pull), nullptr);
  FramePtr released = edit_and_wait(*session, r.release);
  ASSERT_NE(released, nullptr);
  // Pelvis and chest are at rest and the neck and head hang free from the chest, so they are
  // at rest too (to solver precision); on the code before issue 10 the neck sat at
  // (0.967, -0.015, -0.002), the chest-neck segment at 26% of its length.
  EXPECT_LT(distance(joint(released, "neck").position, kNeck), 1e-6);
  EXPECT_LT(distance(joint(released, "head").position, kHead), 1e-6);
}

TEST_F(StgmHistoryTest, UndoAndRedoRestoreTheExactStateOfThatPointOfTheHistory) {
  Repro r;
  r.pull.save = "before-pull";  // the state before the pull: rest
  FramePtr pulled = edit_and_wait(*session, r.pull);
  ASSERT_NE(pulled, nullptr);
  // A twist of the pinned head makes the state depend on the path: only restoring gives it back.
  protocol::PoseDoc twist;
  twist.joints = {{"head", true, std::nullopt, protocol::Quat{0.7071068, 0, 0, 0.7071068}}};
  twist.save = "before-twist";
  FramePtr twisted = edit_and_wait(*session, twist);
  ASSERT_NE(twisted, nullptr);
  // Undo the twist: the head's "before" entry, from the saved state; keeps the state to redo.
  protocol::PoseDoc undo;
  undo.joints = {fixed_at("head", {2.296, -1.146, 0.382})};
  undo.save = "after-twist";
  undo.restore = "before-twist";
  FramePtr undone = edit_and_wait(*session, undo);
  ASSERT_NE(undone, nullptr);
  EXPECT_EQ(undone->joints.size(), pulled->joints.size());
  for (std::size_t j = 0; j < pulled->joints.size(); ++j) {
    EXPECT_EQ(undone->joints[j].position, pulled->joints[j].position) << pulled->joints[j].id;
    EXPECT_EQ(undone->joints[j].rotation, pulled->joints[j].rotation) << pulled->joints[j].id;
  }
  EXPECT_EQ(undone->bytes.size(), pulled->bytes.size());
  protocol::PoseDoc redo = twist;
  redo.save.reset();
  redo.restore = "after-twist";
  FramePtr redone = edit_and_wait(*session, redo);
  ASSERT_NE(redone, nullptr);
  for (std::size_t j = 0; j < twisted->joints.size(); ++j) {
    EXPECT_EQ(redone->joints[j].position, twisted->joints[j].position) << twisted->joints[j].id;
    EXPECT_EQ(redone->joints[j].rotation, twisted->joints[j].rotation) << twisted->joints[j].id;
  }
}

TEST_F(StgmHistoryTest, ResetWithNothingPinnedReturnsTheWholeStructureToRest) {
  const Repro r;
  ASSERT_NE(edit_and_wait(*session, r.pull), nullptr);
  protocol::PoseDoc unpin;
  unpin.replace = true;  // every joint free: the pulled shape stays where it is
  FramePtr free = edit_and_wait(*session, unpin);
  ASSERT_NE(free, nullptr);
  EXPECT_GT(distance(joint(free, "head").position, kHead), 0.1);
  protocol::PoseDoc reset;
  reset.reset = true;
  FramePtr rest = edit_and_wait(*session, reset);
  ASSERT_NE(rest, nullptr);
  const auto skeleton = session->skeleton_doc();
  for (std::size_t j = 0; j < skeleton->joints.size(); ++j) {
    // Rest to rounding (1e-9, the bound): with every joint free the structure is only
    // placed, by the best rigid fit of its rest shape to itself (stgm_branches.h).
    EXPECT_LT(distance(rest->joints[j].position, *skeleton->joints[j].position), 1e-9)
        << skeleton->joints[j].id;
    const protocol::Quat q = rest->joints[j].rotation;
    EXPECT_LT(std::abs(q[0]) + std::abs(q[1]) + std::abs(q[2]), 1e-9) << skeleton->joints[j].id;
    EXPECT_FALSE(rest->joints[j].fixed);
  }
}

TEST_F(StgmHistoryTest, RestoringANameNeverSavedIsRefusedAndChangesNothing) {
  const auto before = protocol::to_json(session->pose());
  protocol::PoseDoc doc;
  doc.joints = {fixed_at("head", {2, 0, 0})};
  doc.restore = "nothing-saved";
  auto edit = session->apply_edit(doc, std::nullopt);
  ASSERT_FALSE(edit.is_ok());
  EXPECT_EQ(edit.error().code, protocol::ErrorCode::kUnknownId);
  EXPECT_EQ(edit.error().path, "/restore");
  EXPECT_EQ(protocol::to_json(session->pose()), before);
}

}  // namespace
}  // namespace tp::server
