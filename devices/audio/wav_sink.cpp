#include "devices/audio/wav_sink.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <thread>

namespace idog::devices::audio {

Status WavSink::Open(const AudioFormat& format) {
  Close();
  // The folder is made if it is missing (the default fallback is in iDog's state folder, which
  // a fresh account does not have yet); if it cannot be, sf_open says why.
  const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
  if (!parent.empty()) {
    std::error_code ignored;
    std::filesystem::create_directories(parent, ignored);
  }
  SF_INFO info{};
  info.samplerate = format.rate_hz;
  info.channels = format.channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  file_ = sf_open(path_.c_str(), SFM_WRITE, &info);
  if (!file_)
    return Status::Error("cannot write the sound file " + path_ + ": " + sf_strerror(nullptr));
  format_ = format;
  frames_ = 0;
  return Status::Ok();
}

Status WavSink::Write(const std::int16_t* samples, std::size_t frames) {
  if (!file_) return Status::Error("the sound file " + path_ + " is not open");
  const sf_count_t n = sf_writef_short(file_, samples, static_cast<sf_count_t>(frames));
  if (n != static_cast<sf_count_t>(frames))
    return Status::Error("writing the sound file " + path_ + " failed");
  frames_ += static_cast<long>(n);
  if (paced_) {
    const auto now = std::chrono::steady_clock::now();
    play_until_ = std::max(play_until_, now) +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(static_cast<double>(n) / format_.rate_hz));
    std::this_thread::sleep_until(play_until_ - std::chrono::milliseconds(100));
  }
  return Status::Ok();
}

void WavSink::Drop() { play_until_ = std::chrono::steady_clock::now(); }

void WavSink::Drain() {
  if (file_) sf_write_sync(file_);
  if (paced_) std::this_thread::sleep_until(play_until_);
}

void WavSink::Close() {
  if (file_) sf_close(file_);
  file_ = nullptr;
}

}  // namespace idog::devices::audio
