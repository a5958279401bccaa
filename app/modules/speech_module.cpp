// Speech as a module: everything the others ask to be said or played, through the speech
// worker (espeak-ng and the earcons on their own thread); mute is the user's toggle.
#include "app/modules/speech_module.hpp"

#include <cstdio>
#include <iterator>

#include "app/language.hpp"
#include "devices/audio/audio_sink.hpp"

namespace idog::app {

SpeechModule::SpeechModule(ModuleContext& context) : Module(context) {}

SpeechModule::~SpeechModule() { Stop(); }

Status SpeechModule::Start() {
  const AudioConfig& audio = ctx_.config.audio;
  if (const Status e = earcons_.Load(audio.earcons); !e.ok())
    ctx_.Warn("speech", "no earcons: " + e.message());
  CatalogueLoad catalogue = LoadCatalogue(audio.language, audio.messages);
  for (const auto& e : catalogue.errors) ctx_.Warn("speech", "message file: " + e);
  messages_ = std::move(catalogue.catalogue);
  auto on_error = [this](const std::string& e) { ctx_.Error("speech", "sound: " + e); };
  speech_ =
      std::make_unique<access::SpeechWorker>(devices::audio::MakeSink(audio.sink), audio.voice,
                                             &earcons_, access::AnnouncerOptions{}, on_error);
  if (const Status s = speech_->Start(); !s.ok()) {
    speech_.reset();
    // A blind user who cannot hear the robot does not know what it does, nor why it stops.
    if (ctx_.config.robot.port != "sim" && audio.without_sound == "refuse") {
      const std::string why = s.message();
      const bool ended = !why.empty() && (why.back() == '?' || why.back() == '.');
      return Status::Error(why + (ended ? " " : ". ") +
                           "A real robot does not guide someone who cannot hear it: connect "
                           "the speaker or sound card (`aplay -l` lists them), or set [audio] "
                           "without_sound = \"guide\" to guide with the handle's vibrations only");
    }
    ctx_.Error("speech", s.message());
    if (!audio.fallback.empty()) {
      ctx_.Log("speech", "speech goes to " + audio.fallback + " instead");
      speech_ = std::make_unique<access::SpeechWorker>(devices::audio::MakeSink(audio.fallback),
                                                       audio.voice, &earcons_,
                                                       access::AnnouncerOptions{}, on_error);
      if (const Status f = speech_->Start(); !f.ok()) {
        ctx_.Error("speech", "no speech at all: " + f.message() + "; guiding goes on without it");
        speech_.reset();
      }
    }
  }
  ctx_.bus.Subscribe<msg::Speech>([this](const msg::Speech& s) {
    if (!speech_) return;
    if (s.kind == msg::Speech::Kind::kEarcon) {
      speech_->Earcon(s.earcon);
    } else {
      speech_->Say(s.announcement);
    }
  });
  ctx_.bus.Subscribe<msg::User>([this](const msg::User& u) {
    if (u.kind == msg::User::Kind::kAction &&
        (u.action == access::UserAction::kLouder || u.action == access::UserAction::kQuieter)) {
      StepLoudness(u.action == access::UserAction::kLouder ? +1 : -1);
      return;
    }
    if (u.kind != msg::User::Kind::kAction || u.action != access::UserAction::kMute) return;
    muted_ = !muted_;
    if (!speech_) return;
    if (!muted_) speech_->SetMuted(false);
    speech_->Earcon("mute");
    speech_->Say({messages_.Text(muted_ ? access::MessageId::kMuted : access::MessageId::kUnmuted),
                  access::Priority::kUrgent,
                  "mute",
                  "",
                  {}});
    if (muted_) speech_->SetMuted(true);
  });
  return Status::Ok();
}

void SpeechModule::StepLoudness(int direction) {
  // Steps of about 3 dB, from a quarter to twice the synthesiser's own loudness.
  static constexpr double kGains[] = {0.25, 0.35, 0.5, 0.7, 1.0, 1.4, 2.0};
  constexpr int kLast = static_cast<int>(std::size(kGains)) - 1;
  const int next = loudness_ + direction;
  access::MessageId said = direction > 0 ? access::MessageId::kLouder : access::MessageId::kQuieter;
  if (next < 0 || next > kLast) {
    said = direction > 0 ? access::MessageId::kLoudest : access::MessageId::kQuietest;
  } else {
    loudness_ = next;
  }
  char line[64];
  std::snprintf(line, sizeof line, "loudness %.2f of the voice's own (the user)",
                kGains[loudness_]);
  ctx_.Log("speech", line);
  if (!speech_) return;
  speech_->SetGain(kGains[loudness_]);  // What follows is said at the new loudness.
  // No topic: every press is its own cause ("Louder." twice is two steps, not a repeat).
  speech_->Say({messages_.Text(said), access::Priority::kUrgent, "", "button", {}});
}

void SpeechModule::SayFinal(const std::string& text, std::chrono::milliseconds wait) {
  if (!speech_) return;
  speech_->Say({text, access::Priority::kUrgent, "state", "stop", {}});
  speech_->Flush(wait);
}

void SpeechModule::Stop() {
  if (speech_) speech_->Stop();
}

}  // namespace idog::app
