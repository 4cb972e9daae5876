// ListenerSet: fan-out to a session's connections (listener_set.h).
#include "listener_set.h"

#include <algorithm>

namespace tp::server {

void ListenerSet::add(std::weak_ptr<SessionListener> listener) {
  std::lock_guard lock(mutex_);
  listeners_.push_back(std::move(listener));
}

void ListenerSet::remove(const SessionListener* listener) {
  std::lock_guard lock(mutex_);
  std::erase_if(listeners_, [&](const std::weak_ptr<SessionListener>& weak) {
    auto l = weak.lock();
    return !l || l.get() == listener;
  });
}

std::size_t ListenerSet::count() const {
  std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(std::count_if(listeners_.begin(), listeners_.end(),
                                                [](const auto& w) { return !w.expired(); }));
}

std::vector<std::shared_ptr<SessionListener>> ListenerSet::live(bool clear) {
  std::vector<std::shared_ptr<SessionListener>> out;
  std::lock_guard lock(mutex_);
  for (auto& weak : listeners_) {
    if (auto l = weak.lock()) out.push_back(std::move(l));
  }
  if (clear) listeners_.clear();
  return out;
}

void ListenerSet::send_frame(const FramePtr& frame) {
  for (auto& l : live()) l->on_frame(frame);
}

void ListenerSet::send_text(std::shared_ptr<const std::string> text) {
  for (auto& l : live()) l->on_text(text);
}

void ListenerSet::close(const char* reason, bool going_away) {
  for (auto& l : live(true)) l->on_session_closed(reason, going_away);
}

}  // namespace tp::server
