// `idog run` end to end: in the simulated world, and on the real drivers against the URG-04LX
// and Create emulators with the camera on a video file.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <sndfile.h>
#include <sys/stat.h>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "devices/sim/synthetic_corridor.hpp"
#include "tests/emulators/create_emulator.hpp"
#include "tests/emulators/urg_emulator.hpp"
#include "tests/support/spawn.hpp"
#include "tests/support/test_dir.hpp"

extern char** environ;

namespace idog::app {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class Run : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::FreshTestDir("run"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  // Starts idog with arguments; stderr goes to a file.
  pid_t Spawn(const std::vector<std::string>& args) {
    std::vector<std::string> all = {IDOG_BINARY};
    all.insert(all.end(), args.begin(), args.end());
    const pid_t pid = idog::testing::SpawnWithLog(all, (dir_ / "stderr.txt").string());
    EXPECT_GT(pid, 0);
    return pid;
  }
  int Wait(pid_t pid) { return idog::testing::WaitExit(pid); }
  std::string Log() {
    std::ifstream in(dir_ / "stderr.txt");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  double WavSeconds(const std::string& path) {
    SF_INFO info{};
    SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
    if (!f) return -1;
    sf_close(f);
    return static_cast<double>(info.frames) / info.samplerate;
  }
  // The one session recorded under a --record folder (app/bus/recorder.hpp).
  std::string Session(const std::string& root) {
    std::vector<fs::path> sessions;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(root, ec)) sessions.push_back(e.path());
    EXPECT_EQ(sessions.size(), 1u) << root;
    return sessions.empty() ? root : sessions[0].string();
  }
  fs::path dir_;
};

TEST_F(Run, GuidesInTheSimulatedWorldAndSaysSo) {
  const std::string wav = (dir_ / "speech.wav").string();
  const std::string cfg =
      Write("sim.toml", "[audio]\nsink = \"wav:" + wav +
                            "\"\nearcons = \"" IDOG_SOUNDS_DIR
                            "\"\n[guide]\nautostart = true\n[sim]\nscenario = \"" IDOG_SCENARIO_DIR
                            "/straight_offset.toml\"\n");
  const pid_t pid =
      Spawn({"run", "--config", cfg, "--duration", "4", "--record", (dir_ / "rec").string()});
  EXPECT_EQ(Wait(pid), 0);
  const std::string rec = Session((dir_ / "rec").string());
  const std::string log = Log();
  EXPECT_NE(log.find("ready"), std::string::npos) << log;
  EXPECT_NE(log.find("idle -> guiding"), std::string::npos) << log;
  EXPECT_NE(log.find("stopping: the run's duration is over"), std::string::npos) << log;
  EXPECT_GT(WavSeconds(wav), 2.0);  // "iDog is ready...", "Guiding.", "Stopped."

  // The recording: every line JSON, every kind of message there, the frames and scans at
  // their rates (15 fps and 10 Hz for 4 s), and the video as long as its index.
  std::map<std::string, int> channels;
  std::ifstream events(rec + "/events.jsonl");
  bool guiding_recorded = false;
  for (std::string line; std::getline(events, line);) {
    const auto j = nlohmann::json::parse(line);
    ++channels[j.at("channel").get<std::string>()];
    if (j.contains("transition") && j["transition"]["to"] == "guiding") guiding_recorded = true;
  }
  EXPECT_TRUE(guiding_recorded);
  for (const char* c :
       {"IDOG_VISION", "IDOG_DRIVE", "IDOG_BASE", "IDOG_STATUS", "IDOG_SPEECH", "IDOG_EVENT"}) {
    EXPECT_GT(channels[c], 0) << c;
  }
  EXPECT_GE(channels["IDOG_DRIVE"], 35);  // 10 Hz.
  int scans = 0;
  std::ifstream scan_file(rec + "/scans.jsonl");
  for (std::string line; std::getline(scan_file, line); ++scans) {
    EXPECT_EQ(nlohmann::json::parse(line).at("ranges_mm").size(), 682u);
  }
  EXPECT_GE(scans, 35);
  int indexed = 0;
  std::ifstream frame_index(rec + "/frames.jsonl");
  for (std::string line; std::getline(frame_index, line);) ++indexed;
#ifdef IDOG_SANITIZED
  EXPECT_GE(indexed, 15);  // Under ASan the renderer and vision are several times slower.
#else
  EXPECT_GE(indexed, 45);  // 15 fps, minus start-up.
#endif
  cv::VideoCapture video(rec + "/frames.avi");
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  for (cv::Mat f; video.read(f); ++frames) EXPECT_EQ(f.cols, 640);
  EXPECT_EQ(frames, indexed);
}

// Each run records into a folder of its own under [record] dir, named by when it began; the
// oldest go first beyond `keep`; a session that alone outgrows max_mb stops recording and the
// guiding goes on (app/bus/recorder.hpp).
TEST_F(Run, EachSessionIsRecordedApartAndTheOldestGoFirst) {
  const std::string root = (dir_ / "sessions").string();
  const std::string cfg = Write(
      "rec.toml", "[audio]\nsink = \"wav:" + (dir_ / "s.wav").string() +
                      "\"\n[guide]\nautostart = true\n[view]\nlisten = \"\"\n[record]\ndir = \"" +
                      root + "\"\nkeep = 2\n");
  fs::create_directories(root + "/holiday photos");  // Not a session: never removed.
  std::vector<std::string> folders;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(Wait(Spawn({"run", "--config", cfg, "--duration", "1"})), 0) << Log();
    const std::string log = Log();
    const auto at = log.find("; recording to ");
    ASSERT_NE(at, std::string::npos) << log;
    folders.push_back(log.substr(at + 15, log.find('\n', at) - at - 15));
    EXPECT_TRUE(fs::exists(folders.back() + "/events.jsonl")) << folders.back();
  }
  EXPECT_NE(folders[0], folders[1]);  // Never over another, even within the same second.
  EXPECT_NE(folders[1], folders[2]);
  EXPECT_FALSE(fs::exists(folders[0])) << "the oldest stays beyond keep = 2";
  EXPECT_TRUE(fs::exists(folders[1]));
  EXPECT_TRUE(fs::exists(folders[2]));
  EXPECT_TRUE(fs::exists(root + "/holiday photos"));
  EXPECT_NE(Log().find("removed the oldest recording " + folders[0]), std::string::npos) << Log();

  // 1 MB: the frames fill it within seconds; the recording stops, the run does not.
  const std::string small = Write(
      "small.toml", "[audio]\nsink = \"wav:" + (dir_ / "s.wav").string() +
                        "\"\n[guide]\nautostart = true\n[view]\nlisten = \"\"\n[record]\ndir = \"" +
                        (dir_ / "small").string() + "\"\nmax_mb = 1\n");
  ASSERT_EQ(Wait(Spawn({"run", "--config", small, "--duration", "6"})), 0) << Log();
  const std::string log = Log();
  EXPECT_NE(log.find("recording stopped: this session alone reached [record] max_mb"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("stopping: the run's duration is over"), std::string::npos) << log;
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "small")) {
    if (e.is_regular_file()) bytes += e.file_size();
  }
  EXPECT_LT(bytes, 2'000'000u);  // 1 MB and at most a second's more.
}

// The shared libraries a running process has mapped (/proc/PID/maps).
std::string Maps(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/maps");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Issue 14: OpenCV's imgcodecs and videoio (and the 240 libraries under them) are loaded only
// when an image file, a video other than Motion-JPEG AVI or a camera other than a YUYV or
// Motion-JPEG webcam is asked for: the simulated world, recorded, needs none of them.
TEST_F(Run, TheSimulatedWorldNeverLoadsTheMediaPlugin) {
  const std::string cfg =
      Write("sim.toml", "[audio]\nsink = \"wav:" + (dir_ / "s.wav").string() +
                            "\"\n[guide]\nautostart = true\n[sim]\nscenario = \"" IDOG_SCENARIO_DIR
                            "/straight_offset.toml\"\n");
  // Recording too: the frames are written as Motion-JPEG AVI without the plugin.
  const pid_t pid =
      Spawn({"run", "--config", cfg, "--duration", "3", "--record", (dir_ / "rec").string()});
  std::string maps;
  for (int i = 0; i < 40 && Log().find("idle -> guiding") == std::string::npos; ++i) {
    std::this_thread::sleep_for(100ms);
  }
  std::this_thread::sleep_for(500ms);
  maps = Maps(pid);
  EXPECT_EQ(Wait(pid), 0) << Log();
  ASSERT_NE(maps.find("libopencv_core"), std::string::npos) << "not the running idog's maps";
  EXPECT_EQ(maps.find("libidog_media"), std::string::npos);
  EXPECT_EQ(maps.find("libopencv_videoio"), std::string::npos);
  EXPECT_EQ(maps.find("libopencv_imgcodecs"), std::string::npos);
}

TEST_F(Run, ABrokenMediaPluginIsAClearErrorNotACrash) {
  const std::string junk = Write("libidog_media.so", "not a shared library");
  const std::string image = Write("frame.png", "not a png either");
  ::setenv("IDOG_MEDIA_PLUGIN", junk.c_str(), 1);
  const pid_t pid = Spawn({"vp", image});
  ::unsetenv("IDOG_MEDIA_PLUGIN");
  EXPECT_NE(Wait(pid), 0);
  const std::string log = Log();
  EXPECT_NE(log.find("cannot load the media plugin " + junk), std::string::npos) << log;
}

TEST_F(Run, VersionSaysTheReleaseAndTheLicence) {
  FILE* p = popen(IDOG_BINARY " --version", "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  EXPECT_EQ(pclose(p), 0);
  EXPECT_EQ(out.rfind("idog 0.", 0), 0u) << out;
  EXPECT_NE(out.find("GNU GPL version 3 or later"), std::string::npos) << out;
}

TEST_F(Run, AnInvalidConfigNeverMovesTheRobot) {
  const std::string cfg = Write("bad.toml", "[robot]\nmax_speed_mps = 3\n");
  EXPECT_EQ(Wait(Spawn({"run", "--config", cfg, "--duration", "1"})), 2);
  EXPECT_NE(Log().find("'robot.max_speed_mps' is 3"), std::string::npos);
}

// Under a service nobody beside the user reads the log: the refusal is said aloud, through the
// sound output the file names though other lines of it are wrong, after the "refused" earcon.
TEST_F(Run, AnInvalidConfigIsSaidAloudBeforeTheExit) {
  const std::string wav = (dir_ / "said.wav").string();
  const std::string cfg = Write("bad.toml", "[robot]\nmax_speed_mps = 3\n[audio]\nsink = \"wav:" +
                                                wav + "\"\nvoice = \"en-us\"\n");
  EXPECT_EQ(Wait(Spawn({"run", "--config", cfg})), 2);
  EXPECT_NE(Log().find("said \"The settings file has errors. iDog will not move.\" through"),
            std::string::npos)
      << Log();
  EXPECT_GT(WavSeconds(wav), 2.0);  // The earcon (0.48 s), a pause and the sentence.
  // A file that is not there: said too, in its own words.
  fs::remove(wav);
  EXPECT_EQ(Wait(Spawn({"run", "--config", (dir_ / "nope.toml").string()})), 2);
  EXPECT_NE(Log().find("cannot open the config file: it does not exist"), std::string::npos);
  EXPECT_NE(Log().find("The settings file is missing. iDog will not move."), std::string::npos)
      << Log();
}

// A real robot's config with none of its devices there (unplugged, or the wrong names): what
// the blind user hears is each missing device, once, in one sentence after the time to open,
// and nothing that says a problem was fixed; the log holds each device's error once, not
// every 100 ms.
TEST_F(Run, DevicesMissingAreSaidOnceInPlainWordsAndNeverFixed) {
  const std::string d = dir_.string();
  const std::string cfg = Write(
      "real.toml", "[camera]\nsource = \"/dev/video97\"\n[lidar]\nport = \"" + d +
                       "/lidar\"\n[robot]\nport = \"" + d + "/base\"\n[handle]\ndevice = \"" + d +
                       "/handle\"\n[audio]\nsink = \"wav:" + d +
                       "/speech.wav\"\nearcons = \"" IDOG_SOUNDS_DIR "\"\n[view]\nlisten = \"\"\n");
  // The base's port was never there: the guardian says there was nothing to stop (no alarm),
  // and the run ends as it should.
  EXPECT_EQ(
      Wait(Spawn({"run", "--config", cfg, "--duration", "6", "--record", (dir_ / "rec").string()})),
      0)
      << Log();
  const std::string rec = Session((dir_ / "rec").string());
  std::string said;
  std::ifstream events(rec + "/events.jsonl");
  for (std::string line; std::getline(events, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.at("channel") == "IDOG_SPEECH" && j.contains("say")) said += j["say"].get<std::string>() + "\n";
  }
  EXPECT_EQ(said, "Not answering: camera, laser, robot base, handle. Check their cables.\n")
      << said;
  const std::string log = Log();
  const auto count = [&](const std::string& what) {
    int n = 0;
    for (auto p = log.find(what); p != std::string::npos; p = log.find(what, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("camera: the camera device is not open"), 1) << log;
  EXPECT_EQ(count("robot base: open failed"), 1) << log;
  EXPECT_EQ(count("laser scanner: open failed"), 1) << log;
  EXPECT_EQ(count("-> fault"), 0) << log;
  EXPECT_EQ(count("MAY STILL BE MOVING"), 0) << log;
  EXPECT_EQ(count("was never there while iDog ran"), 1) << log;
  EXPECT_LT(count("\n"), 25) << log;
}

// A real robot whose sound output will not open does not start: its blind user could not hear
// what it does, nor why it stops. Nothing is opened, nothing moves; the log says what to do.
// Told to guide without sound, it does (the handle's vibrations, speech kept in the WAV).
TEST_F(Run, ARealRobotWithoutSoundDoesNotStartUnlessToldToGuideWithoutIt) {
  const std::string d = dir_.string();
  const std::string devices = "[camera]\nsource = \"/dev/video97\"\n[lidar]\nport = \"" + d +
                              "/lidar\"\n[robot]\nport = \"" + d + "/base\"\n[handle]\ndevice = \"" +
                              d + "/handle\"\n[view]\nlisten = \"\"\n";
  const std::string audio = "[audio]\nsink = \"idog_no_such_device\"\nfallback = \"wav:" + d +
                            "/speech.wav\"\nearcons = \"" IDOG_SOUNDS_DIR "\"\n";
  const std::string refuse = Write("refuse.toml", devices + audio);
  EXPECT_NE(Wait(Spawn({"run", "--config", refuse, "--duration", "3"})), 0) << Log();
  std::string log = Log();
  EXPECT_NE(log.find("ALSA cannot open 'idog_no_such_device'"), std::string::npos) << log;
  EXPECT_NE(log.find("A real robot does not guide someone who cannot hear it"), std::string::npos)
      << log;
  EXPECT_NE(log.find("without_sound = \"guide\""), std::string::npos) << log;
  EXPECT_EQ(log.find("open failed"), std::string::npos) << log;  // No device was opened.
  EXPECT_EQ(log.find("idle -> guiding"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(d + "/speech.wav"));
  const std::string guide = Write("guide.toml", devices + audio + "without_sound = \"guide\"\n");
  EXPECT_EQ(Wait(Spawn({"run", "--config", guide, "--duration", "3"})), 0) << Log();
  log = Log();
  EXPECT_NE(log.find("speech goes to wav:" + d + "/speech.wav instead"), std::string::npos) << log;
  EXPECT_NE(log.find("robot base: open failed"), std::string::npos) << log;
}

// A base's port that was there for a moment of the run and is gone at its end (unplugged): the
// base may have been driven and cannot be told to stop, so the guardian says so and the exit
// is not 0. (Never there at all: nothing to stop, as above.)
TEST_F(Run, ABasePortThatCameAndWentLeavesTheWarning) {
  const std::string d = dir_.string();
  const std::string cfg =
      Write("real.toml", "[camera]\nsource = \"/dev/video97\"\n[lidar]\nport = \"" + d +
                             "/lidar\"\n[robot]\nport = \"" + d + "/base\"\n[handle]\ndevice = \"none\"\n"
                             "[audio]\nsink = \"wav:" + d + "/speech.wav\"\nearcons = \"" IDOG_SOUNDS_DIR
                             "\"\n[view]\nlisten = \"\"\n");
  const pid_t pid = Spawn({"run", "--config", cfg, "--duration", "3"});
  std::this_thread::sleep_for(1000ms);
  fs::create_symlink("/dev/null", dir_ / "base");
  std::this_thread::sleep_for(300ms);
  fs::remove(dir_ / "base");
  EXPECT_EQ(Wait(pid), 1) << Log();
  EXPECT_NE(Log().find("THE BASE MAY STILL BE MOVING"), std::string::npos) << Log();
  EXPECT_EQ(Log().find("was never there"), std::string::npos) << Log();
}

// Runs `f` on the emulators' thread and waits for its answer.
template <typename F>
auto OnLoop(boost::asio::io_context& io, F f) {
  std::promise<decltype(f())> p;
  boost::asio::post(io, [&] { p.set_value(f()); });
  return p.get_future().get();
}

TEST_F(Run, DrivesTheRealDriversOnEmulatorsAndStopsOnBumpAndSignal) {
  boost::asio::io_context io;
  auto work = boost::asio::make_work_guard(io);
  testing::UrgEmulatorOptions uo;
  uo.link = (dir_ / "urg").string();
  uo.scans = {std::vector<std::uint16_t>(682, 1100)};  // Walls 1.1 m to the sides, nothing ahead.
  for (int i = 0; i < 682; ++i) {
    const double a = (44 + i - 384) * 2 * M_PI / 1024;
    const double side = std::abs(std::sin(a)) > 0.05 ? 1.1 / std::abs(std::sin(a)) : 5000;
    uo.scans[0][static_cast<std::size_t>(i)] =
        static_cast<std::uint16_t>(std::min(5000.0, side * 1000));
  }
  testing::UrgEmulator urg(io.get_executor(), uo);
  testing::CreateEmulatorOptions co;
  co.link = (dir_ / "create").string();
  testing::CreateEmulator create(io.get_executor(), co);
  ASSERT_TRUE(urg.Start());
  ASSERT_TRUE(create.Start());
  std::thread loop([&] { io.run(); });

  const std::string video = (dir_ / "walk.avi").string();
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, {640, 480});
    for (int i = 0; i < 10; ++i) {
      idog::devices::sim::SyntheticCorridorOptions o;
      o.seed = static_cast<std::uint64_t>(i + 1);
      w.write(idog::devices::sim::DrawSyntheticCorridor(o));
    }
  }
  const std::string wav = (dir_ / "speech.wav").string();
  const std::string cfg = Write(
      "real.toml", "[camera]\nsource = \"" + video + "\"\n[lidar]\nport = \"" + uo.link +
                       "\"\n[robot]\nport = \"" + co.link + "\"\n[audio]\nsink = \"wav:" + wav +
                       "\"\nearcons = \"" IDOG_SOUNDS_DIR "\"\n[guide]\nautostart = true\n");
  const pid_t pid = Spawn({"run", "--config", cfg});
  std::this_thread::sleep_for(2500ms);
  // The recorded walk standing in for the webcam is read without the media plugin (issue 14).
  const std::string maps = Maps(pid);
  ASSERT_NE(maps.find("libopencv_core"), std::string::npos) << "not the running idog's maps";
  EXPECT_EQ(maps.find("libidog_media"), std::string::npos);
  EXPECT_EQ(maps.find("libopencv_videoio"), std::string::npos);
  const auto rx = OnLoop(io, [&] { return create.received(); });
  ASSERT_GE(rx.size(), 2u) << Log();
  EXPECT_EQ(rx[0], 128);  // Start
  EXPECT_EQ(rx[1], 131);  // Safe
  EXPECT_TRUE(OnLoop(io, [&] { return create.moving(); })) << Log();
  EXPECT_EQ(OnLoop(io, [&] { return urg.streaming(); }), true);

  const auto bumped = std::chrono::steady_clock::now();
  OnLoop(io, [&] {
    create.SetBump(true, false);
    return 0;
  });
  while (OnLoop(io, [&] { return create.moving(); }) &&
         std::chrono::steady_clock::now() - bumped < 1s) {
    std::this_thread::sleep_for(2ms);
  }
  const double bump_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - bumped).count();
  EXPECT_FALSE(OnLoop(io, [&] { return create.moving(); })) << Log();
  EXPECT_LT(bump_ms, 100);  // The bound: a sensor frame (15 ms) and the robot module.
  std::printf("bump to stop: %.0f ms\n", bump_ms);
  // And it stays stopped while the bumper is pressed.
  std::this_thread::sleep_for(300ms);
  EXPECT_FALSE(OnLoop(io, [&] { return create.moving(); })) << Log();

  kill(pid, SIGTERM);
  EXPECT_EQ(Wait(pid), 0);
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(OnLoop(io, [&] { return create.moving(); }));
  EXPECT_FALSE(OnLoop(io, [&] { return urg.streaming(); }));  // QT was sent.
  const std::string log = Log();
  EXPECT_NE(log.find("guiding -> fault: I bumped into something"), std::string::npos) << log;
  EXPECT_NE(log.find("stopping: asked to end (SIGTERM)"), std::string::npos) << log;
  EXPECT_GT(WavSeconds(wav), 1.0);
  work.reset();
  io.stop();
  loop.join();
}

TEST_F(Run, AnObstacleTurnsItAwayAndAStalledLaserStopsIt) {
  boost::asio::io_context io;
  auto work = boost::asio::make_work_guard(io);
  testing::UrgEmulatorOptions uo;
  uo.link = (dir_ / "urg").string();
  uo.scans = {std::vector<std::uint16_t>(682, 0)};  // Nothing within reach: a wide open space.
  testing::UrgEmulator urg(io.get_executor(), uo);
  testing::CreateEmulatorOptions co;
  co.link = (dir_ / "create").string();
  testing::CreateEmulator create(io.get_executor(), co);
  ASSERT_TRUE(urg.Start());
  ASSERT_TRUE(create.Start());
  std::thread loop([&] { io.run(); });
  const std::string video = (dir_ / "walk.avi").string();
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, {640, 480});
    for (int i = 0; i < 10; ++i) w.write(idog::devices::sim::DrawSyntheticCorridor({}));
  }
  const std::string cfg =
      Write("real.toml", "[camera]\nsource = \"" + video + "\"\n[lidar]\nport = \"" + uo.link +
                             "\"\n[robot]\nport = \"" + co.link +
                             "\"\n[audio]\nsink = \"wav:" + (dir_ / "s.wav").string() +
                             "\"\nearcons = \"" IDOG_SOUNDS_DIR "\"\n[guide]\nautostart = true\n");
  const pid_t pid = Spawn({"run", "--config", cfg});
  std::this_thread::sleep_for(2000ms);
  ASSERT_TRUE(OnLoop(io, [&] { return create.moving(); })) << Log();
  // Someone steps in front, 0.45 m from the laser.
  const auto t0 = std::chrono::steady_clock::now();
  OnLoop(io, [&] {
    urg.InjectObstacle(450, 20.0);
    return 0;
  });
  auto turning = [&] {
    return OnLoop(
        io, [&] { return !create.moving() || (!create.direct() && create.radius_mm() != -32768); });
  };
  while (!turning() && std::chrono::steady_clock::now() - t0 < 1s) std::this_thread::sleep_for(5ms);
  const double react_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(turning());
  EXPECT_LT(react_ms, 150);  // The bound: one scan (100 ms) plus 50 ms.
  std::printf("obstacle to turning away: %.0f ms\n", react_ms);
  // Clear again, then the laser stalls: the base must stop.
  OnLoop(io, [&] {
    urg.InjectObstacle(0, 0);
    return 0;
  });
  std::this_thread::sleep_for(2500ms);
  const auto t1 = std::chrono::steady_clock::now();
  OnLoop(io, [&] {
    urg.InjectStall(true);
    return 0;
  });
  while (OnLoop(io, [&] { return create.moving(); }) &&
         std::chrono::steady_clock::now() - t1 < 2s) {
    std::this_thread::sleep_for(5ms);
  }
  const double stop_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  EXPECT_FALSE(OnLoop(io, [&] { return create.moving(); }));
  // The bound: 0.3 s after the last scan, which came before the stall began; 20 ms
  // allowed for the emulator's thread and the link.
  EXPECT_LT(stop_ms, 320);
  std::printf("laser stall to stop: %.0f ms\n", stop_ms);
  std::this_thread::sleep_for(300ms);  // The next control period enters the fault and says so.
  kill(pid, SIGTERM);
  EXPECT_EQ(Wait(pid), 0);
  const std::string log = Log();
  EXPECT_NE(log.find("-> avoiding: there is an obstacle ahead"), std::string::npos) << log;
  EXPECT_NE(log.find("-> fault: the laser scanner stopped working"), std::string::npos) << log;
  work.reset();
  io.stop();
  loop.join();
}

// Issue 11's defect, found with an independent URG-04LX emulator: with an obstacle held 0.3 m
// ahead across -20..+20 degrees, after the first Drive 0 the base got Drive 0 alternating with
// forward arcs (273, 223, ... 73 mm/s) for half a second. From the first stop on, while the
// obstacle stays, no command may move the robot forward, from any layer.
TEST_F(Run, AHeldObstacleGetsNoForwardCommandAfterTheFirstStop) {
  boost::asio::io_context io;
  auto work = boost::asio::make_work_guard(io);
  testing::UrgEmulatorOptions uo;
  uo.link = (dir_ / "urg").string();
  uo.scans = {std::vector<std::uint16_t>(682, 0)};
  testing::UrgEmulator urg(io.get_executor(), uo);
  testing::CreateEmulatorOptions co;
  co.link = (dir_ / "create").string();
  testing::CreateEmulator create(io.get_executor(), co);
  ASSERT_TRUE(urg.Start());
  ASSERT_TRUE(create.Start());
  std::thread loop([&] { io.run(); });
  const std::string video = (dir_ / "walk.avi").string();
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, {640, 480});
    for (int i = 0; i < 10; ++i) w.write(idog::devices::sim::DrawSyntheticCorridor({}));
  }
  const std::string cfg =
      Write("real.toml", "[camera]\nsource = \"" + video + "\"\n[lidar]\nport = \"" + uo.link +
                             "\"\n[robot]\nport = \"" + co.link +
                             "\"\n[audio]\nsink = \"wav:" + (dir_ / "s.wav").string() +
                             "\"\nearcons = \"" IDOG_SOUNDS_DIR "\"\n[guide]\nautostart = true\n");
  const pid_t pid = Spawn({"run", "--config", cfg});
  const auto t0 = std::chrono::steady_clock::now();
  while (!OnLoop(io, [&] {
    return create.moving() && !create.drives().empty() && create.drives().back().Forward();
  }) && std::chrono::steady_clock::now() - t0 < 5s) {
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(OnLoop(io, [&] { return create.moving(); })) << Log();
  std::this_thread::sleep_for(1000ms);  // Up to speed.
  const std::size_t before = OnLoop(io, [&] {
    urg.InjectObstacle(300, 20.0);
    return create.drives().size();
  });
  std::this_thread::sleep_for(1500ms);  // The obstacle stays.
  const auto drives = OnLoop(io, [&] { return create.drives(); });
  kill(pid, SIGTERM);
  EXPECT_EQ(Wait(pid), 0);
  std::size_t first_stop = drives.size();
  for (std::size_t i = before; i < drives.size(); ++i) {
    if (drives[i].IsStop()) {
      first_stop = i;
      break;
    }
  }
  ASSERT_LT(first_stop, drives.size()) << "never stopped for the obstacle";
  EXPECT_LE(first_stop - before, 2u);  // Within a scan and a period.
  int forward = 0, spins = 0;
  for (std::size_t i = first_stop; i < drives.size(); ++i) {
    if (drives[i].Forward()) {
      ++forward;
      ADD_FAILURE() << "forward command " << i - first_stop
                    << " after the first stop: " << drives[i].velocity_mm_s << " mm/s, radius "
                    << drives[i].radius_mm;
    }
    spins += !drives[i].IsStop() && !drives[i].Forward();
  }
  EXPECT_EQ(forward, 0);
  EXPECT_GT(drives.size() - first_stop, 10u);  // The test saw the commands that followed.
  EXPECT_GT(spins, 0);                         // It turns away (paper 3.4), in place.
  std::printf("after the first stop: %zu commands, %d spins, %d forward\n",
              drives.size() - first_stop, spins, forward);
  work.reset();
  io.stop();
  loop.join();
}

TEST_F(Run, SelftestPassesInTheSimulatorWithAWavSinkAndSaysItInJson) {
  const std::string wav = (dir_ / "selftest.wav").string();
  const std::string cfg = Write("sim.toml", "[audio]\nsink = \"wav:" + wav +
                                                "\"\nearcons = \"" IDOG_SOUNDS_DIR
                                                "\"\n[sim]\nscenario = \"" IDOG_SCENARIO_DIR
                                                "/straight_offset.toml\"\n"
                                                "[view]\nlisten = \"127.0.0.1:0\"\n");
  const std::string out = (dir_ / "out.json").string();
  const int rc = std::system(
      (std::string(IDOG_BINARY) + " selftest --json --config " + cfg + " > " + out).c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 0);
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_NE(line.find("\"passed\":true"), std::string::npos) << line;
  for (const char* name :
       {"config", "camera", "lidar", "base", "handle", "audio", "vision", "closed loop", "view"}) {
    EXPECT_NE(line.find(std::string("\"name\":\"") + name + "\""), std::string::npos) << name;
  }
  EXPECT_GT(WavSeconds(wav), 1.0);  // The test phrase and the summary were spoken.
  // Said in plain words, each thing by what it is: no "lidar", no "closed loop".
  EXPECT_NE(line.find("\"said\":\"Self test passed. The camera works. The laser works. The robot "
                      "base works. The handle works. The sound works. The corridor finder works. "
                      "The guide works. The web page works.\""),
            std::string::npos)
      << line;
}

TEST_F(Run, SelftestChecksTheRealDriversOnEmulators) {
  boost::asio::io_context io;
  auto work = boost::asio::make_work_guard(io);
  testing::UrgEmulatorOptions uo;
  uo.link = (dir_ / "urg").string();
  testing::UrgEmulator urg(io.get_executor(), uo);
  testing::CreateEmulatorOptions co;
  co.link = (dir_ / "create").string();
  testing::CreateEmulator create(io.get_executor(), co);
  ASSERT_TRUE(urg.Start());
  ASSERT_TRUE(create.Start());
  std::thread loop([&] { io.run(); });
  const std::string cfg =
      Write("real.toml", "[camera]\nsource = \"/dev/video93\"\n[lidar]\nport = \"" + uo.link +
                             "\"\n[robot]\nport = \"" + co.link + "\"\n[audio]\nsink = \"wav:" +
                             (dir_ / "s.wav").string() + "\"\nearcons = \"" IDOG_SOUNDS_DIR "\"\n");
  const std::string out = (dir_ / "report.txt").string();
  const int rc =
      std::system((std::string(IDOG_BINARY) + " selftest --config " + cfg + " > " + out).c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 1);  // No camera at /dev/video93.
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string report = ss.str();
  EXPECT_NE(report.find("FAIL camera      no camera at /dev/video93"), std::string::npos) << report;
  EXPECT_NE(report.find("ok   lidar       SOKUIKI Sensor URG-04LX"), std::string::npos) << report;
  EXPECT_NE(report.find("ok   base        OI mode safe, battery 98 %"), std::string::npos)
      << report;
  // What the user hears: what does not work first, then what does.
  EXPECT_NE(report.find("Said: \"Self test: something is wrong. The camera is not answering. Check "
                        "its cable. The laser works. The robot base works."),
            std::string::npos)
      << report;
  work.reset();
  io.stop();
  loop.join();
}

// Issue 11: with the laser simulated and the scenario unreadable, the laser check read through
// an empty optional (a crash). It must report the problem.
TEST_F(Run, SelftestOfASimulatedLaserWithoutItsScenarioReportsIt) {
  const std::string wav = (dir_ / "selftest.wav").string();
  const std::string cfg =
      Write("sim.toml", "[audio]\nsink = \"wav:" + wav +
                            "\"\nearcons = \"" IDOG_SOUNDS_DIR "\"\n[sim]\nscenario = \"" +
                            (dir_ / "missing.toml").string() + "\"\n");
  const std::string out = (dir_ / "out.json").string();
  const int rc = std::system(
      (std::string(IDOG_BINARY) + " selftest --json --config " + cfg + " > " + out + " 2> /dev/null")
          .c_str());
  ASSERT_TRUE(WIFEXITED(rc)) << "ended by a signal";
  EXPECT_EQ(WEXITSTATUS(rc), 2);  // An invalid config, as config check says.
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(ss.str().substr(0, ss.str().find('\n')));
  // The simulated world is what would run: its missing scenario is the config's mistake, said
  // with its line and where it was looked for, before any device is tried.
  bool config_said = false;
  for (const auto& c : j.at("checks")) {
    if (c.at("name") == "config") {
      EXPECT_FALSE(c.at("passed").get<bool>());
      EXPECT_NE(c.at("detail").get<std::string>().find("an error: "), std::string::npos) << c;
      EXPECT_NE(c.at("detail").get<std::string>().find((dir_ / "missing.toml").string()),
                std::string::npos) << c;
      config_said = true;
    }
  }
  EXPECT_TRUE(config_said) << ss.str();
}

TEST_F(Run, SelftestOfAnInvalidConfigFails) {
  const std::string cfg = Write("bad.toml", "[camera]\nfps = 0\n");
  const int rc = std::system(
      (std::string(IDOG_BINARY) + " selftest --json --config " + cfg + " > /dev/null 2>&1")
          .c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
}

}  // namespace
}  // namespace idog::app
