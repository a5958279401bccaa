#include "accessibility/earcons.hpp"

#include <numbers>
#include <algorithm>
#include <cmath>

#include <sndfile.h>

namespace idog::access {
namespace {


struct Tone {
  double start_s, length_s, f0_hz, f1_hz, gain;  // A sweep from f0 to f1.
};

std::vector<Tone> Recipe(const std::string& name) {
  if (name == "start") return {{0.00, 0.10, 523.3, 523.3, 0.5}, {0.11, 0.14, 784.0, 784.0, 0.5}};
  if (name == "stop") return {{0.00, 0.10, 784.0, 784.0, 0.5}, {0.11, 0.16, 392.0, 392.0, 0.5}};
  if (name == "obstacle")
    return {{0.00, 0.06, 1318.5, 1318.5, 0.6},
            {0.09, 0.06, 1318.5, 1318.5, 0.6},
            {0.18, 0.06, 1318.5, 1318.5, 0.6}};
  if (name == "fault") return {{0.00, 0.35, 220.0, 196.0, 0.6}};
  if (name == "battery_low")
    return {{0.00, 0.15, 330.0, 330.0, 0.5}, {0.20, 0.15, 262.0, 262.0, 0.5}};
  if (name == "speed_up") return {{0.00, 0.12, 600.0, 900.0, 0.45}};
  if (name == "speed_down") return {{0.00, 0.12, 900.0, 600.0, 0.45}};
  if (name == "mute") return {{0.00, 0.08, 440.0, 440.0, 0.35}};
  if (name == "button") return {{0.00, 0.03, 2000.0, 2000.0, 0.3}};
  // iDog will not start (its settings are wrong): three low tones, the last falling.
  if (name == "refused")
    return {{0.00, 0.11, 196.0, 196.0, 0.6},
            {0.16, 0.11, 196.0, 196.0, 0.6},
            {0.32, 0.14, 196.0, 147.0, 0.6}};
  return {};
}

}  // namespace

const std::vector<std::string>& EarconNames() {
  static const std::vector<std::string> names = {"start",      "stop",        "obstacle",
                                                 "fault",      "battery_low", "speed_up",
                                                 "speed_down", "mute",        "button",
                                                 "refused"};
  return names;
}

std::vector<std::int16_t> MakeEarcon(const std::string& name, int rate_hz) {
  const std::vector<Tone> tones = Recipe(name);
  double end = 0;
  for (const Tone& t : tones) end = std::max(end, t.start_s + t.length_s);
  std::vector<double> mix(static_cast<std::size_t>(std::ceil((end + 0.02) * rate_hz)), 0.0);
  for (const Tone& t : tones) {
    const auto n = static_cast<std::size_t>(t.length_s * rate_hz);
    const auto first = static_cast<std::size_t>(t.start_s * rate_hz);
    const double fade = std::min(0.008, t.length_s / 4) * rate_hz;  // 8 ms raised-cosine edges.
    double phase = 0;
    for (std::size_t i = 0; i < n && first + i < mix.size(); ++i) {
      const double u = static_cast<double>(i) / static_cast<double>(n);
      phase += 2 * std::numbers::pi * (t.f0_hz + (t.f1_hz - t.f0_hz) * u) / rate_hz;
      double env = 1.0;
      const double di = static_cast<double>(i), dn = static_cast<double>(n);
      if (di < fade) env = 0.5 - 0.5 * std::cos(std::numbers::pi * di / fade);
      if (dn - di < fade) env = std::min(env, 0.5 - 0.5 * std::cos(std::numbers::pi * (dn - di) / fade));
      // A little of the third harmonic makes small speakers carry the tone.
      mix[first + i] += t.gain * env * (0.85 * std::sin(phase) + 0.15 * std::sin(3 * phase));
    }
  }
  std::vector<std::int16_t> out(mix.size());
  for (std::size_t i = 0; i < mix.size(); ++i) {
    out[i] = static_cast<std::int16_t>(std::lround(std::clamp(mix[i], -1.0, 1.0) * 32767.0));
  }
  return out;
}

Status EarconBank::Load(const std::string& dir, int rate_hz) {
  sounds_.clear();
  for (const std::string& name : EarconNames()) {
    const std::string path = dir + "/" + name + ".wav";
    SF_INFO info{};
    SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
    if (!f) return Status::Error("cannot read the earcon " + path + ": " + sf_strerror(nullptr));
    if (info.channels != 1 || info.samplerate != rate_hz) {
      sf_close(f);
      return Status::Error("the earcon " + path + " must be mono at " + std::to_string(rate_hz) +
                           " Hz");
    }
    // An earcon comes before the words: a short sound, read whole (never what a file claims).
    if (info.frames <= 0 || info.frames > static_cast<sf_count_t>(kMaxEarconSeconds) * rate_hz) {
      sf_close(f);
      return Status::Error("the earcon " + path + " must be a sound of at most " +
                           std::to_string(kMaxEarconSeconds) + " s");
    }
    std::vector<std::int16_t> samples(static_cast<std::size_t>(info.frames));
    sf_readf_short(f, samples.data(), info.frames);
    sf_close(f);
    sounds_[name] = std::move(samples);
  }
  return Status::Ok();
}

const std::vector<std::int16_t>& EarconBank::Get(const std::string& name) const {
  static const std::vector<std::int16_t> empty;
  const auto it = sounds_.find(name);
  return it == sounds_.end() ? empty : it->second;
}

}  // namespace idog::access
