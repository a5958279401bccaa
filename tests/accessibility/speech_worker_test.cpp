// The speech worker end to end into a WAV file. espeak-ng is one per process: this file has its
// own test program, and each worker is started and stopped in turn.
#include "accessibility/speech_worker.hpp"

#include <sndfile.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "devices/audio/alsa_sink.hpp"
#include "devices/audio/wav_sink.hpp"

namespace idog::access {
namespace {

namespace fs = std::filesystem;

long WavFrames(const std::string& path) {
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f) return -1;
  sf_close(f);
  return static_cast<long>(info.frames);
}

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("idog_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(SpeechWorker, SpeaksWithItsEarconIntoTheSink) {
  EarconBank bank;
  ASSERT_TRUE(bank.Load(IDOG_SOUNDS_DIR).ok());
  const std::string path = TempPath("speech.wav");
  {
    SpeechWorker w(std::make_unique<devices::audio::WavSink>(path), {}, &bank);
    ASSERT_TRUE(w.Start().ok());
    w.Say({"Guiding.", Priority::kNormal, "state", "start"});
    w.Say({"Guiding.", Priority::kNormal, "state", "start"});  // Nothing changed: dropped.
    w.Flush();
    const SpeechStats s = w.stats();
    EXPECT_EQ(s.spoken, 1);
    EXPECT_EQ(s.dropped, 1);
    ASSERT_EQ(s.latency_ms.size(), 1u);
    w.Stop();
  }
  const long frames = WavFrames(path);
  const long earcon = static_cast<long>(bank.Get("start").size());
  EXPECT_GT(frames, earcon + 22050 / 4);  // The earcon, then at least a quarter second of words.
  EXPECT_LT(frames, earcon + 22050 * 2);
  fs::remove(path);
}

// The RMS of a WAV's samples, on a 0..1 scale.
double WavRms(const std::string& path) {
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f) return -1;
  std::vector<short> samples(static_cast<std::size_t>(info.frames));
  sf_readf_short(f, samples.data(), info.frames);
  sf_close(f);
  double sum = 0;
  for (const short v : samples) sum += static_cast<double>(v) * v;
  return samples.empty() ? 0 : std::sqrt(sum / static_cast<double>(samples.size())) / 32768.0;
}

// The user's louder and quieter: the same words at half the gain have half the loudness, at
// twice it about twice (clipped where the voice peaks).
TEST(SpeechWorker, TheGainMakesItQuieterOrLouder) {
  std::vector<double> rms;
  for (const double gain : {1.0, 0.5, 2.0}) {
    const std::string path = TempPath("gain.wav");
    {
      SpeechWorker w(std::make_unique<devices::audio::WavSink>(path), {}, nullptr);
      ASSERT_TRUE(w.Start().ok());
      w.SetGain(gain);
      w.Say({"The corridor ends. Left or right?", Priority::kNormal, "state", ""});
      w.Flush();
      w.Stop();
    }
    rms.push_back(WavRms(path));
    fs::remove(path);
  }
  ASSERT_GT(rms[0], 0.02);
  EXPECT_NEAR(rms[1] / rms[0], 0.5, 0.02);
  EXPECT_GT(rms[2] / rms[0], 1.6);
  EXPECT_LE(rms[2] / rms[0], 2.0);
}

TEST(SpeechWorker, AnUrgentMessageInterruptsALongOne) {
  const std::string path = TempPath("interrupt.wav");
  SpeechStats s;
  {
    SpeechWorker w(std::make_unique<devices::audio::WavSink>(path, /*paced=*/true), {}, nullptr);
    ASSERT_TRUE(w.Start().ok());
    const std::string chatter =
        "Speed zero point three five metres a second. Battery eighty percent. The corridor is long "
        "and straight and "
        "there is nothing ahead for as far as I can see.";
    w.Say({chatter, Priority::kChatty, "status", ""});
    std::this_thread::sleep_for(std::chrono::milliseconds(150));  // It has begun.
    EXPECT_EQ(w.Say({"Obstacle ahead.", Priority::kUrgent, "obstacle", ""}),
              Announcer::Decision::kInterrupt);
    w.Flush();
    s = w.stats();
    w.Stop();
  }
  EXPECT_EQ(s.interrupted, 1);
  EXPECT_EQ(s.spoken, 1);
  // Far less than the whole chatter (about 8 s) plus the warning.
  EXPECT_LT(WavFrames(path), 22050 * 5);
  fs::remove(path);
}

TEST(SpeechWorker, WithoutASoundCardItReportsOnceAndKeepsGoing) {
  std::vector<std::string> errors;
  std::mutex mu;
  SpeechWorker w(std::make_unique<devices::audio::AlsaSink>("idog_no_such_device"), {}, nullptr, {},
                 [&](const std::string& e) {
                   std::lock_guard<std::mutex> lock(mu);
                   errors.push_back(e);
                 });
  const Status s = w.Start();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no sound output"), std::string::npos);
  EXPECT_EQ(w.Say({"Guiding.", Priority::kNormal, "state", ""}), Announcer::Decision::kQueued);
  // The worker may already be on the first one, which the urgent one then interrupts.
  EXPECT_NE(w.Say({"Obstacle ahead.", Priority::kUrgent, "obstacle", ""}),
            Announcer::Decision::kDropped);
  w.Flush();
  const SpeechStats after = w.stats();
  EXPECT_EQ(after.spoken + after.interrupted, 2);  // Taken and let go: the queue never backs up.
  EXPECT_GE(after.spoken, 1);
  w.Stop();
  std::lock_guard<std::mutex> lock(mu);
  EXPECT_TRUE(errors.empty());  // Said once, by Start(); nothing more while it goes on.
}

}  // namespace
}  // namespace idog::access

namespace idog::access {
namespace {

TEST(SpeechWorker, ButtonEarconsAreMixedIntoSpeechAtOnce) {
  EarconBank bank;
  ASSERT_TRUE(bank.Load(IDOG_SOUNDS_DIR).ok());
  const std::string path = TempPath("mix.wav");
  SpeechStats s;
  {
    SpeechWorker w(std::make_unique<devices::audio::WavSink>(path, true), {}, &bank);
    ASSERT_TRUE(w.Start().ok());
    w.Earcon("button");  // Alone, over silence.
    w.Flush();
    w.Say({"Speed zero point three five metres a second.", Priority::kChatty, "status", ""});
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    w.Earcon("button");  // During the speech: mixed in, not queued behind it.
    w.Flush();
    s = w.stats();
    w.Stop();
  }
  EXPECT_EQ(s.spoken, 1);
  EXPECT_EQ(s.interrupted, 0);
  ASSERT_EQ(s.latency_ms.size(), 3u);  // Two earcons and one phrase.
  const long frames = WavFrames(path);
  const long button = static_cast<long>(bank.Get("button").size());
  // The file is the lone earcon plus the phrase: the second earcon added no time.
  EXPECT_GT(frames, button + 22050);
  fs::remove(path);
}

}  // namespace
}  // namespace idog::access
