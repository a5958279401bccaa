#include "accessibility/speech_worker.hpp"

#include <algorithm>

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

void SpeechWorker::Earcon(const std::string& name) {
  if (!earcons_) return;
  const auto& e = earcons_->Get(name);
  if (e.empty()) return;
  std::lock_guard<std::mutex> lock(mu_);
  overlay_ = e;  // A new earcon replaces one still sounding.
  overlay_pos_ = 0;
  overlay_at_ = Now();
  cv_.notify_one();
}

void SpeechWorker::MixOverlay(std::int16_t* piece, std::size_t n) {
  std::lock_guard<std::mutex> lock(mu_);
  if (overlay_pos_ >= overlay_.size()) return;
  if (overlay_pos_ == 0) stats_.latency_ms.push_back(Ms(Now() - overlay_at_));
  for (std::size_t i = 0; i < n && overlay_pos_ < overlay_.size(); ++i, ++overlay_pos_) {
    piece[i] =
        static_cast<std::int16_t>(std::clamp(piece[i] + overlay_[overlay_pos_], -32768, 32767));
  }
}

void SpeechWorker::SetMuted(bool muted) {
  std::lock_guard<std::mutex> lock(mu_);
  announcer_.SetMuted(muted);
}

void SpeechWorker::Flush(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  idle_cv_.wait_for(lock, timeout, [this] {
    return !busy_ && announcer_.waiting() == 0 && overlay_pos_ >= overlay_.size();
  });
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

bool SpeechWorker::Play(const std::int16_t* samples, std::size_t n, const Announcement* a,
                        bool* first) {
  constexpr std::size_t kPiece = 441;  // 20 ms at 22050 Hz.
  std::int16_t piece[kPiece];
  for (std::size_t i = 0; i < n; i += kPiece) {
    if (interrupt_) return false;
    const std::size_t m = std::min(kPiece, n - i);
    if (samples) {
      std::copy(samples + i, samples + i + m, piece);
    } else {
      std::fill(piece, piece + m, 0);
    }
    if (a && *first) {
      *first = false;
      std::lock_guard<std::mutex> lock(mu_);
      stats_.latency_ms.push_back(Ms(Now() - a->pushed_at));
    }
    MixOverlay(piece, m);
    if (const double g = gain_; g != 1.0) {
      for (std::size_t k = 0; k < m; ++k) {
        piece[k] = static_cast<std::int16_t>(std::clamp(piece[k] * g, -32768.0, 32767.0));
      }
    }
    if (!sink_ok_) continue;  // No device: the sound is lost, the worker goes on.
    const Status s = sink_->Write(piece, m);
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
  idle_cv_.notify_all();  // Start() returns `s`: it is not reported twice through on_error_.

  while (true) {
    Announcement a;
    {
      std::unique_lock<std::mutex> lock(mu_);
      busy_ = false;
      idle_cv_.notify_all();
      cv_.wait(lock, [this] {
        return stop_ || announcer_.waiting() > 0 || overlay_pos_ < overlay_.size();
      });
      if (stop_) break;
      if (announcer_.waiting() == 0) {
        // Only an earcon to sound: play it over silence.
        const std::size_t left = overlay_.size() - overlay_pos_;
        busy_ = true;
        interrupt_ = false;
        lock.unlock();
        bool unused = false;
        Play(nullptr, left, nullptr, &unused);
        if (sink_ok_) sink_->Drain();
        continue;
      }
      a = *announcer_.Next(Now());
      busy_ = true;
      interrupt_ = false;
    }
    bool first = true, completed = true;
    if (earcons_ && !a.earcon.empty()) {
      const auto& e = earcons_->Get(a.earcon);
      completed = Play(e.data(), e.size(), &a, &first);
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
        completed = Play(p, n, &a, &first);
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
