// Writes queued one after another on an Asio stream (a serial port, a pty master): a command
// goes out only when the one before it has, in the order given. The buffer being written is
// owned by the operation, so Clear() (after a failure) never frees memory a write still uses,
// and a write that completes after Clear() or after the queue is destroyed does nothing.
//
// Threading: Push(), Clear() and the error callback run on the stream's executor thread.
#pragma once

#include <utility>  // Before Asio under C++20 with Boost 1.74.

#include <deque>
#include <functional>
#include <memory>

#include <boost/asio/write.hpp>

namespace idog::devices {

template <typename Stream, typename Buffer>
class WriteQueue {
 public:
  // `on_error` hears every failed write except a cancellation (the stream was closed).
  WriteQueue(Stream& stream, std::function<void(const boost::system::error_code&)> on_error)
      : stream_(stream), on_error_(std::move(on_error)), state_(std::make_shared<State>()) {}

  void Push(Buffer bytes) {
    state_->queue.push_back(std::move(bytes));
    if (!state_->in_flight) Next();
  }
  void Clear() {
    state_->queue.clear();
    state_->in_flight = false;
    ++state_->generation;
  }

 private:
  struct State {
    std::deque<Buffer> queue;
    bool in_flight = false;
    int generation = 0;
  };

  void Next() {
    if (state_->queue.empty() || !stream_.is_open()) return;
    auto bytes = std::make_shared<Buffer>(std::move(state_->queue.front()));
    state_->queue.pop_front();
    state_->in_flight = true;
    std::weak_ptr<State> weak = state_;
    const int generation = state_->generation;
    boost::asio::async_write(
        stream_, boost::asio::buffer(*bytes),
        [this, weak, bytes, generation](const boost::system::error_code& e, std::size_t) {
          const auto state = weak.lock();
          if (!state || state->generation != generation) return;
          state->in_flight = false;
          if (e) {
            if (e != boost::asio::error::operation_aborted && on_error_) on_error_(e);
            return;
          }
          Next();
        });
  }

  Stream& stream_;
  std::function<void(const boost::system::error_code&)> on_error_;
  std::shared_ptr<State> state_;
};

}  // namespace idog::devices
