// The speech module (DESIGN.md, accessibility).
#pragma once

#include <utility>

#include <chrono>
#include <memory>
#include <string>

#include "accessibility/speech_worker.hpp"
#include "app/modules/module.hpp"

namespace idog::app {

// Speech: espeak-ng on its worker, earcons, the announcement policy; mute is the user's.
class SpeechModule : public Module {
 public:
  explicit SpeechModule(ModuleContext& context);
  ~SpeechModule() override;
  const char* name() const override { return "speech"; }
  Status Start() override;
  void Stop() override;
  // Says `text` urgently and waits (at most `wait`) until it has been played: the shutdown path.
  void SayFinal(const std::string& text, std::chrono::milliseconds wait);

 private:
  // Louder or quieter by a step, said at the new loudness (the user's up or down, clicked
  // twice).
  void StepLoudness(int direction);

  access::MessageCatalogue messages_ = access::MessageCatalogue::English();
  access::EarconBank earcons_;
  std::unique_ptr<access::SpeechWorker> speech_;
  bool muted_ = false;
  int loudness_ = 4;  // A step of StepLoudness's; 4 is the synthesiser's own.
};

}  // namespace idog::app
