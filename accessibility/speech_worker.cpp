#include "accessibility/speech_worker.hpp"

namespace idog::access {
namespace {

std::chrono::nanoseconds Now() { return std::chrono::steady_clock::now().time_since_epoch(); }
double Ms(std::chrono::nanoseconds d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

}  // namespace

SpeechWorker::SpeechWorker(std::unique_ptr<devices::audio::AudioSink> sink, VoiceOptions voice,
                           const EarconBank* earcons, AnnouncerOptions policy,
                           std::function<void(const std::string&)> on_error)
    : sink_(std::move(sink)),
      voice_(std::move(voice)),
      earcons_(earcons),
      on_error_(std::move(on_error)),
      announcer_(policy) {}

SpeechWorker::~SpeechWorker() { Stop(); }

Status SpeechWorker::Start() {
  std::unique_lock<std::mutex> lock(mu_);
  if (thread_.joinable()) return start_status_;
  thread_ = std::thread([this] { Run(); });
  idle_cv_.wait(lock, [this] { return started_; });
  return start_status_;
}

Announcer::Decision SpeechWorker::Say(Announcement a) {
  a.pushed_at = Now();
  std::lock_guard<std::mutex> lock(mu_);
  const Announcer::Decision d = announcer_.Push(a.pushed_at, a);
  if (d == Announcer::Decision::kInterrupt) interrupt_ = true;
  if (d == Announcer::Decision::kDropped) ++stats_.dropped;
  cv_.notify_one();
  return d;
}

void SpeechWorker::SetMuted(bool muted) {
  std::lock_guard<std::mutex> lock(mu_);
  announcer_.SetMuted(muted);
}

void SpeechWorker::Flush(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  idle_cv_.wait_for(lock, timeout, [this] { return !busy_ && announcer_.waiting() == 0; });
}

void SpeechWorker::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    interrupt_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

SpeechStats SpeechWorker::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

bool SpeechWorker::Play(const std::int16_t* samples, std::size_t n, const Announcement& a,
                        bool* first) {
  constexpr std::size_t kPiece = 441;  // 20 ms at 22050 Hz.
  for (std::size_t i = 0; i < n; i += kPiece) {
    if (interrupt_) return false;
    if (*first) {
      *first = false;
      std::lock_guard<std::mutex> lock(mu_);
      stats_.latency_ms.push_back(Ms(Now() - a.pushed_at));
    }
    if (!sink_ok_) continue;  // No device: the words are lost, the worker goes on.
    const Status s = sink_->Write(samples + i, std::min(kPiece, n - i));
    if (!s.ok()) {
      sink_ok_ = false;
      {
        std::lock_guard<std::mutex> lock(mu_);
        ++stats_.device_errors;
      }
      if (on_error_) on_error_(s.message());
    }
  }
  return true;
}

void SpeechWorker::Run() {
  SpeechSynth synth;  // espeak-ng lives and dies on this thread.
  Status s = synth.Init(voice_);
  const bool synth_ok = s.ok();
  if (synth_ok) {
    const Status o = sink_->Open({synth.sample_rate(), 1});
    sink_ok_ = o.ok();
    if (!o.ok()) s = o;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    start_status_ = s;
    started_ = true;
  }
  idle_cv_.notify_all();
  if (!s.ok() && on_error_) on_error_(s.message());

  while (true) {
    Announcement a;
    {
      std::unique_lock<std::mutex> lock(mu_);
      busy_ = false;
      idle_cv_.notify_all();
      cv_.wait(lock, [this] { return stop_ || announcer_.waiting() > 0; });
      if (stop_) break;
      a = *announcer_.Next(Now());
      busy_ = true;
      interrupt_ = false;
    }
    bool first = true, completed = true;
    if (earcons_ && !a.earcon.empty()) {
      const auto& e = earcons_->Get(a.earcon);
      completed = Play(e.data(), e.size(), a, &first);
    }
    if (completed && !a.text.empty() && synth_ok) {
      const auto t0 = Now();
      bool first_chunk = true;
      synth.Speak(a.text, [&](const std::int16_t* p, std::size_t n) {
        if (first_chunk) {
          first_chunk = false;
          std::lock_guard<std::mutex> lock(mu_);
          stats_.synthesis_ms.push_back(Ms(Now() - t0));  // Time to the first audio.
        }
        completed = Play(p, n, a, &first);
        return completed;
      });
    }
    if (!completed && sink_ok_) sink_->Drop();
    if (completed && sink_ok_) sink_->Drain();
    std::lock_guard<std::mutex> lock(mu_);
    announcer_.Finished();
    if (completed)
      ++stats_.spoken;
    else
      ++stats_.interrupted;
  }
  sink_->Close();
}

}  // namespace idog::access
