// The live view as a module (issue 16).
#pragma once

#include <utility>

#include <cstddef>
#include <deque>
#include <memory>

#include <nlohmann/json.hpp>

#include "app/modules/module.hpp"

namespace idog::app::view {
struct Request;
struct Outcome;
}  // namespace idog::app::view

namespace idog::app {

// The live view (issue 16; the paper's control window): a local web page for the caregiver and
// the engineer, served from [view] listen. It reads the bus like any module; Stop from the page
// is for anyone, start, speed and tuning need the token; every command from it goes on the bus
// as the handle's do, is logged and is said.
class ViewModule : public Module {
 public:
  explicit ViewModule(ModuleContext& context);
  ~ViewModule() override;
  const char* name() const override { return "view"; }
  Status Start() override;
  void Stop() override;
  // The port it listens on (0: not listening).
  unsigned short port() const;

 private:
  struct State;
  void Tick();
  void Send(const nlohmann::json& j);
  static void Keep(std::deque<nlohmann::json>& list, const nlohmann::json& item, std::size_t most);
  nlohmann::json StateJson();
  nlohmann::json ScanJson();
  nlohmann::json Hello();
  view::Outcome OnRequest(const view::Request& r);
  void SayLater(access::MessageId id);

  std::unique_ptr<State> s_;
  access::MessageCatalogue messages_;
};

}  // namespace idog::app
