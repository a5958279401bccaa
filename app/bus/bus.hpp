// The in-process bus of typed messages (DESIGN.md, "Run time"; paper 3.1). A module publishes a
// message from any thread; the bus delivers it to every subscriber on the io_context thread, in
// the order published, so subscribers need no locks. A transport (the LCM one) taps the
// messages published here to send them on, and injects the ones it receives; those are
// delivered like local ones but never handed back to the transport, so nothing echoes.
#pragma once

#include <utility>

#include <functional>
#include <memory>
#include <typeindex>
#include <unordered_map>
#include <vector>

#include <boost/asio.hpp>

namespace idog::app {

enum class Origin { kLocal, kRemote };

class Bus {
 public:
  explicit Bus(boost::asio::any_io_executor executor) : executor_(std::move(executor)) {}
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // From any thread. Delivery happens on the executor, after the caller returns.
  template <class M>
  void Publish(M message) {
    boost::asio::post(executor_, [this, m = std::move(message)] { Deliver(m, Origin::kLocal); });
  }
  // A message received by a transport (on the executor's thread or posted there).
  template <class M>
  void Inject(M message) {
    boost::asio::post(executor_, [this, m = std::move(message)] { Deliver(m, Origin::kRemote); });
  }

  // On the executor's thread (or before it runs). Handlers live as long as the bus; a handler
  // must not subscribe to its own message type.
  template <class M>
  void Subscribe(std::function<void(const M&)> handler) {
    Handlers<M>().push_back({[h = std::move(handler)](const M& m, Origin) { h(m); }, false});
  }
  // Only what was published in this process: for a transport's outgoing side.
  template <class M>
  void SubscribeLocal(std::function<void(const M&)> handler) {
    Handlers<M>().push_back({[h = std::move(handler)](const M& m, Origin) { h(m); }, true});
  }

  // How many messages were delivered (tests, the bench).
  long delivered() const { return delivered_; }

 private:
  template <class M>
  struct Entry {
    std::function<void(const M&, Origin)> fn;
    bool local_only;
  };
  struct Slot {
    virtual ~Slot() = default;
  };
  template <class M>
  struct TypedSlot : Slot {
    std::vector<Entry<M>> entries;
  };

  template <class M>
  std::vector<Entry<M>>& Handlers() {
    auto& slot = slots_[std::type_index(typeid(M))];
    if (!slot) slot = std::make_unique<TypedSlot<M>>();
    return static_cast<TypedSlot<M>&>(*slot).entries;
  }

  template <class M>
  void Deliver(const M& m, Origin origin) {
    ++delivered_;
    auto it = slots_.find(std::type_index(typeid(M)));
    if (it == slots_.end()) return;
    auto& entries = static_cast<TypedSlot<M>&>(*it->second).entries;
    // By index: a handler may subscribe another handler while this runs.
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (origin == Origin::kRemote && entries[i].local_only) continue;
      entries[i].fn(m, origin);
    }
  }

  boost::asio::any_io_executor executor_;
  std::unordered_map<std::type_index, std::unique_ptr<Slot>> slots_;
  long delivered_ = 0;
};

}  // namespace idog::app
