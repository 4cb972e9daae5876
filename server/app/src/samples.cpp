// Sample meshes from core/shapes.h.
#include "samples.h"

#include "tensepose/bridge/skeleton_convert.h"

namespace tp::server {
namespace {

std::shared_ptr<const Sample> make(std::string name, std::string description,
                                   GeneratedShape shape) {
  auto sample = std::make_shared<Sample>();
  sample->name = std::move(name);
  sample->description = std::move(description);
  sample->skeleton = bridge::to_doc(shape.skeleton, 1.0, 1.5);
  sample->shape = std::move(shape);
  return sample;
}

}  // namespace

void SampleLibrary::generate() {
  if (!samples_.empty()) return;
  samples_.push_back(make("bar", "capped cylinder along +x with a straight skeleton", make_bar()));
  samples_.push_back(make("creature", "four-legged creature with neck and tail", make_creature()));
}

std::shared_ptr<const Sample> SampleLibrary::find(const std::string& name) {
  std::lock_guard lock(mutex_);
  generate();
  for (const auto& s : samples_) {
    if (s->name == name) return s;
  }
  return nullptr;
}

nlohmann::json SampleLibrary::list() {
  std::lock_guard lock(mutex_);
  generate();
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : samples_) {
    out.push_back({{"name", s->name},
                   {"description", s->description},
                   {"vertices", s->shape.mesh.num_vertices()},
                   {"faces", s->shape.mesh.num_faces()},
                   {"joints", s->shape.skeleton.joints.size()}});
  }
  return {{"samples", std::move(out)}};
}

}  // namespace tp::server
