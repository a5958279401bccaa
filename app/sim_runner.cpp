#include "app/sim_runner.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "devices/sim/sim_base.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_lidar.hpp"
#include "nav_core/laser_scan.hpp"
#include "nav_core/scan_filters.hpp"

namespace idog::app {
namespace {

using devices::sim::Scenario;
constexpr double kPi = 3.14159265358979323846;

std::chrono::nanoseconds Ns(double s) { return std::chrono::nanoseconds(std::llround(s * 1e9)); }

// Tracks when a condition first holds continuously for `hold_s`.
struct HeldSince {
  bool holding = false;
  double since = 0;
  std::optional<double> done;
  void Update(double t, bool ok, double hold_s) {
    if (done) return;
    if (!ok) {
      holding = false;
      return;
    }
    if (!holding) {
      holding = true;
      since = t;
    }
    if (t - since >= hold_s) done = since;
  }
};

}  // namespace

SimResult RunScenario(const Scenario& sc, const SimRunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  SimResult res;
  res.scenario = sc.name;
  devices::sim::World world = sc.world;
  devices::sim::SimCamera camera(sc.camera);
  devices::sim::LidarModel lidar_model;
  devices::sim::SimLidar lidar(lidar_model, sc.world.texture_seed + 11);
  devices::sim::SimBase base(devices::sim::BaseModel{}, sc.start);

  nav::VpOptions vp =
      sc.vision_method == "paper" ? nav::VpOptions::Paper() : nav::VpOptions::Default();
  if (sc.outdoor) vp.scene = nav::VpScene::kOutdoor;
  nav::VanishingPointEstimator estimator(vp);
  nav::ControlOptions control;
  control.camera_hfov_deg = sc.camera.hfov_deg;
  if (sc.set_speed_mps) control.set_speed_mps = *sc.set_speed_mps;
  nav::GuideController controller(control);

  const double dt = 0.01, control_period = control.period_s, scan_period = 0.1;
  const double frame_period = 1.0 / sc.camera_fps;
  double next_frame = 0, next_scan = 0, next_control = 0;
  std::optional<int> deviation;
  std::vector<cv::Point2d> points;
  int found = 0;
  bool touching = false, started = false;
  std::optional<double> parallel_s;
  HeldSince settled;
  double heading_ss = 0, lateral_ss = 0;
  int heading_n = 0, lateral_n = 0;
  devices::sim::RobotPose last = base.pose();

  const int steps = static_cast<int>(std::ceil(sc.duration_s / dt));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    if (t + 1e-9 >= next_frame) {
      next_frame += frame_period;
      const cv::Mat frame =
          camera.Render(world, base.pose(), t, static_cast<std::uint64_t>(res.frames));
      const nav::VpReport r = estimator.Estimate(frame, nav::ZeroClock(), options.keep_edges);
      ++res.frames;
      found += r.found ? 1 : 0;
      deviation = r.deviation;
      if (options.on_frame) options.on_frame(frame, r);
    }
    if (t + 1e-9 >= next_scan) {
      next_scan += scan_period;
      const nav::LaserScan scan = nav::MovingMedian(lidar.Scan(world, base.pose(), t), 3);
      points = nav::ScanToPoints(scan, lidar_model.mount);
    }
    if (t + 1e-9 >= next_control) {
      next_control += control_period;
      nav::ControlInputs in;
      in.vision_deviation = deviation;
      in.points_in_robot_frame = points;
      in.events.bumper = base.bumper();
      in.odometry_yaw_rad = base.pose().yaw_rad;
      if (!started) {
        in.events.command = nav::UserCommand::kStart;  // The simulator starts at once.
        started = true;
      }
      const nav::ControlOutput out = controller.Update(Ns(t), in);
      if (out.transition) {
        nav::GuideTransition tr = *out.transition;
        if (tr.reason == nav::GuideReason::kUserStart && res.transitions.empty()) {
          tr.reason = nav::GuideReason::kAutostart;
        }
        res.transitions.push_back(tr);
        if (tr.to == nav::GuideState::kAvoiding || tr.to == nav::GuideState::kPaused ||
            tr.to == nav::GuideState::kFault) {
          ++res.stops;
        }
      }
      base.Command(out.command);
      res.trace.push_back({t, base.pose(), out.state, out.speed_mps});

      const double heading_deg = base.pose().yaw_rad * 180 / kPi;
      if (!parallel_s && std::abs(heading_deg) < 2.0) parallel_s = t;
      settled.Update(t, std::abs(heading_deg) < 2.0 && std::abs(base.pose().y_m) < 0.10, 1.0);
      if (settled.done) {
        heading_ss += heading_deg * heading_deg;
        ++heading_n;
        lateral_ss += base.pose().y_m * base.pose().y_m;
        ++lateral_n;
      }
    }
    base.Step(world, t, dt);
    const devices::sim::RobotPose& p = base.pose();
    res.distance_m += std::hypot(p.x_m - last.x_m, p.y_m - last.y_m);
    last = p;
    const double r = base.model().radius_m;
    res.min_clearance_m =
        std::min(res.min_clearance_m, world.Clearance({p.x_m, p.y_m}, r, t, true));
    const double side = world.SideWallY();
    res.min_wall_clearance_m = std::min(res.min_wall_clearance_m, side - std::abs(p.y_m) - r);
    if (base.bumper() && !touching) ++res.collisions;
    touching = base.bumper();
    res.duration_s = t;
    if (sc.goal_x_m && p.x_m >= *sc.goal_x_m) {
      res.reached_goal = true;
      break;
    }
    if (options.realtime) {
      std::this_thread::sleep_until(wall_start +
                                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(t + dt)));
    }
  }
  res.time_to_parallel_s = parallel_s;
  res.time_to_settle_s = settled.done;
  res.heading_rms_deg = heading_n ? std::sqrt(heading_ss / heading_n) : 0.0;
  res.lateral_rms_m = lateral_n ? std::sqrt(lateral_ss / lateral_n) : 0.0;
  res.vision_found_ratio = res.frames ? static_cast<double>(found) / res.frames : 0.0;
  res.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return res;
}

cv::Mat PlotRun(const Scenario& sc, const SimResult& res) {
  const devices::sim::World& w = sc.world;
  const int width = 1400, margin = 50;
  const double side = w.SideWallY();
  double x_max = w.length_m;
  if (!res.trace.empty())
    x_max = std::min(w.length_m, std::max(10.0, res.trace.back().pose.x_m + 5.0));
  const double sx = (width - 2 * margin) / (x_max + 1.0);
  const double sy = std::min(sx * 8.0, 240.0 / side);  // Lateral stretch, at most 8x.
  const int height = static_cast<int>(2 * side * sy) + 2 * margin + 50;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  auto P = [&](double x, double y) {
    return cv::Point(static_cast<int>(margin + (x + 1.0) * sx),
                     static_cast<int>(margin + (side - y) * sy));
  };
  // Walls or facades, and the sidewalk's edges.
  cv::line(img, P(-1, side), P(x_max, side), cv::Scalar(0, 0, 0), 2);
  cv::line(img, P(-1, -side), P(x_max, -side), cv::Scalar(0, 0, 0), 2);
  if (w.kind == devices::sim::WorldKind::kSidewalk) {
    for (double y : {w.width_m / 2, -w.width_m / 2})
      cv::line(img, P(-1, y), P(x_max, y), cv::Scalar(150, 150, 150), 1);
  }
  for (const auto& d : w.doors) {
    if (d.x_m > x_max) continue;
    const double y = d.left ? side : -side;
    cv::line(img, P(d.x_m, y), P(d.x_m + d.width_m, y), cv::Scalar(60, 120, 200), 5);
  }
  cv::line(img, P(0, 0), P(x_max, 0), cv::Scalar(210, 210, 210), 1);  // The middle.
  // Obstacles at the start, with the track of moving ones over the run.
  for (const auto& o : w.obstacles) {
    const double t_end = res.duration_s;
    if (o.velocity_mps.x != 0 || o.velocity_mps.y != 0) {
      const cv::Point2d a = o.CentreAt(0), b = o.CentreAt(t_end);
      cv::line(img, P(a.x, a.y), P(b.x, b.y), cv::Scalar(180, 180, 255), 1);
    }
    const cv::Point2d c = o.CentreAt(0);
    if (o.shape == devices::sim::Obstacle::Shape::kCylinder) {
      cv::ellipse(img, P(c.x, c.y),
                  cv::Size(std::max(2, int(o.radius_m * sx)), std::max(2, int(o.radius_m * sy))), 0,
                  0, 360, cv::Scalar(0, 0, 200), cv::FILLED);
    } else {
      cv::rectangle(img, P(c.x - o.size_m.x / 2, c.y + o.size_m.y / 2),
                    P(c.x + o.size_m.x / 2, c.y - o.size_m.y / 2), cv::Scalar(0, 0, 200),
                    cv::FILLED);
    }
  }
  // The path, coloured by state.
  for (std::size_t i = 1; i < res.trace.size(); ++i) {
    const auto& a = res.trace[i - 1];
    const auto& b = res.trace[i];
    cv::Scalar c(0, 160, 0);
    if (b.state == nav::GuideState::kAvoiding) c = cv::Scalar(0, 140, 255);
    if (b.state == nav::GuideState::kPaused || b.state == nav::GuideState::kFault)
      c = cv::Scalar(0, 0, 255);
    cv::line(img, P(a.pose.x_m, a.pose.y_m), P(b.pose.x_m, b.pose.y_m), c, 2, cv::LINE_AA);
  }
  // Where the state changed.
  for (const auto& tr : res.transitions) {
    for (const auto& s : res.trace) {
      if (std::abs(s.t_s - std::chrono::duration<double>(tr.at).count()) < 0.051) {
        cv::drawMarker(img, P(s.pose.x_m, s.pose.y_m), cv::Scalar(120, 0, 120), cv::MARKER_DIAMOND,
                       10, 2);
        break;
      }
    }
  }
  // Scale along x every 5 m.
  for (double x = 0; x <= x_max; x += 5) {
    cv::line(img, P(x, -side) + cv::Point(0, 4), P(x, -side) + cv::Point(0, 10),
             cv::Scalar(0, 0, 0), 1);
    cv::putText(img, std::to_string(static_cast<int>(x)) + " m", P(x, -side) + cv::Point(-10, 24),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  char text[300];
  char clearance[48] = "no obstacles";
  if (res.min_clearance_m < 1e8) {
    std::snprintf(clearance, sizeof clearance, "min clearance %.2f m", res.min_clearance_m);
  }
  std::snprintf(text, sizeof text, "%s: %.1f s, %.1f m, collisions %d, %s, stops %d",
                res.scenario.c_str(), res.duration_s, res.distance_m, res.collisions, clearance,
                res.stops);
  cv::putText(img, text, cv::Point(margin, height - 30), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(text, sizeof text,
                "green guiding, orange avoiding, red stopped, diamonds = state changes; lateral "
                "distances x%.1f",
                sy / sx);
  cv::putText(img, text, cv::Point(margin, height - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  return img;
}

}  // namespace idog::app
