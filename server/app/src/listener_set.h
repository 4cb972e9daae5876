// ListenerSet: the WebSocket connections of one session and the one fan-out loop that reaches
// them (the shape of Boost.Beast's websocket chat example, shared_state: a mutex-guarded set of
// weak references, copied to strong ones under the lock and called outside it, so a slow or
// closing connection never blocks the sender and never keeps itself alive through the set).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tensepose/protocol/pose_doc.h"

namespace tp::server {

// One computed frame, shared by every connection that sends it.
struct Frame {
  std::uint32_t number = 0;
  std::uint32_t edit_seq = 0;
  std::uint64_t edit_counter = 0;   // edits applied before this frame (server-internal order)
  std::vector<std::uint8_t> bytes;  // header + joint states + Draco payload
  std::vector<protocol::JointStateDoc> joints;  // the same joint states, with ids, for GET /pose
};
using FramePtr = std::shared_ptr<const Frame>;

// A WebSocket connection of the session. Called from worker and HTTP threads: implementations
// only hand the data to their own I/O context.
class SessionListener {
 public:
  virtual ~SessionListener() = default;
  virtual void on_frame(FramePtr frame) = 0;
  virtual void on_text(std::shared_ptr<const std::string> message) = 0;
  // going_away: the session moved to another replica (close 1001: reconnect), else it is gone.
  virtual void on_session_closed(const char* reason, bool going_away) = 0;
};

class ListenerSet {
 public:
  void add(std::weak_ptr<SessionListener> listener);
  // Also forgets listeners that are gone.
  void remove(const SessionListener* listener);
  std::size_t count() const;

  void send_frame(const FramePtr& frame);
  void send_text(std::shared_ptr<const std::string> text);
  // Tells every listener the session is closed and forgets them all.
  void close(const char* reason, bool going_away);

 private:
  // The live listeners, copied under the lock (emptying the set when `clear`).
  std::vector<std::shared_ptr<SessionListener>> live(bool clear = false);

  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<SessionListener>> listeners_;
};

}  // namespace tp::server
