#include "nav_core/laser/people_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace idog::nav {

bool PeopleTracker::Moving(const Track& t) const {
  return t.hits >= options_.min_hits &&
         std::hypot(t.velocity_mps.x, t.velocity_mps.y) > options_.moving_mps;
}

std::vector<int> PeopleTracker::Update(double now_s, const Pose2d& robot,
                                       const std::vector<cv::Point2d>& points,
                                       const std::vector<bool>& skip) {
  std::vector<int> owner(points.size(), -1);
  const double dt = tracks_.empty() ? 0 : std::clamp(now_s - last_s_, 0.0, 1.0);
  last_s_ = now_s;

  // Returns in bearing order, split where neighbours are far apart.
  std::vector<std::size_t> order;
  order.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i < skip.size() && skip[i]) continue;
    order.push_back(i);
  }
  // Each bearing once, not two for every comparison the sort makes (the same comparisons).
  std::vector<double> bearing(points.size());
  for (const std::size_t i : order) bearing[i] = std::atan2(points[i].y, points[i].x);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return bearing[a] < bearing[b]; });
  struct Group {
    std::vector<std::size_t> members;
    cv::Point2d centre;
    double size = 0;
  };
  std::vector<Group> groups;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const cv::Point2d& p = points[order[k]];
    if (groups.empty() ||
        cv::norm(p - points[groups.back().members.back()]) > options_.cluster_gap_m) {
      groups.push_back({});
    }
    groups.back().members.push_back(order[k]);
  }
  std::vector<Group> objects;
  for (Group& g : groups) {
    const cv::Point2d first = points[g.members.front()], last = points[g.members.back()];
    g.size = cv::norm(first - last);
    if (g.size > options_.max_object_m) continue;
    cv::Point2d sum(0, 0);
    for (std::size_t i : g.members) sum += points[i];
    g.centre = robot.ToWorld(sum / static_cast<double>(g.members.size()));
    objects.push_back(std::move(g));
  }

  // Greedy nearest matching: every pair within the gate, closest first.
  struct Pair {
    double d;
    std::size_t object, track;
  };
  std::vector<Pair> pairs;
  for (std::size_t o = 0; o < objects.size(); ++o) {
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      const cv::Point2d predicted = tracks_[t].position_m + tracks_[t].velocity_mps * dt;
      const double d = cv::norm(objects[o].centre - predicted);
      if (d <= options_.gate_m) pairs.push_back({d, o, t});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> object_track(objects.size(), -1);
  std::vector<bool> track_taken(tracks_.size(), false);
  for (const Pair& p : pairs) {
    if (object_track[p.object] >= 0 || track_taken[p.track]) continue;
    object_track[p.object] = static_cast<int>(p.track);
    track_taken[p.track] = true;
  }
  for (std::size_t o = 0; o < objects.size(); ++o) {
    if (object_track[o] >= 0) {
      Track& t = tracks_[static_cast<std::size_t>(object_track[o])];
      if (dt > 0) {
        const cv::Point2d measured = (objects[o].centre - t.position_m) / dt;
        t.velocity_mps += options_.velocity_gain * (measured - t.velocity_mps);
      }
      t.position_m = objects[o].centre;
      t.last_seen_s = now_s;
      t.size_m = objects[o].size;
      t.returns = static_cast<int>(objects[o].members.size());
      ++t.hits;
    } else {
      Track t;
      t.id = next_id_++;
      t.position_m = objects[o].centre;
      t.first_seen_s = t.last_seen_s = now_s;
      t.hits = 1;
      t.size_m = objects[o].size;
      t.returns = static_cast<int>(objects[o].members.size());
      object_track[o] = static_cast<int>(tracks_.size());
      tracks_.push_back(t);
    }
  }

  // Forget what has not been seen for a while; keep the owners' indices right.
  std::vector<int> remap(tracks_.size(), -1);
  std::vector<Track> kept;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    if (now_s - tracks_[t].last_seen_s > options_.forget_s) continue;
    remap[t] = static_cast<int>(kept.size());
    kept.push_back(tracks_[t]);
  }
  tracks_.swap(kept);
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const int t = object_track[o] >= 0 ? remap[static_cast<std::size_t>(object_track[o])] : -1;
    for (std::size_t i : objects[o].members) owner[i] = t;
  }
  return owner;
}

}  // namespace idog::nav
