#include "app/lcm/convert.hpp"

#include <cmath>

#include "app/bus/json.hpp"

namespace idog::app::lcmbus {
namespace {

const char* ToStringOf(nav::GuideState s) { return nav::ToString(s); }
const char* ToStringOf(nav::GuideReason r) { return nav::ToString(r); }
const char* ToStringOf(access::HapticCue c) { return access::ToString(c); }
const char* ToStringOf(msg::User::Direction d) { return msg::ToString(d); }

template <class E, int kLast>
std::optional<E> ByName(const std::string& name) {
  for (int i = 0; i <= kLast; ++i) {
    const E e = static_cast<E>(i);
    if (name == ToStringOf(e)) return e;
  }
  return std::nullopt;
}

std::optional<nav::GuideState> State(const std::string& s) {
  return ByName<nav::GuideState, static_cast<int>(nav::GuideState::kFault)>(s);
}
std::optional<nav::GuideReason> Reason(const std::string& s) {
  return ByName<nav::GuideReason, static_cast<int>(nav::GuideReason::kNoRoomToTurn)>(s);
}

}  // namespace

idog_lcm::vision_t ToLcm(const msg::Vision& m) {
  idog_lcm::vision_t l;
  l.t_us = m.t_us;
  l.frame = m.frame;
  l.found = m.found;
  l.deviation = static_cast<std::int16_t>(m.deviation ? *m.deviation : -1);
  l.vp_x = m.vp_x;
  l.vp_y = m.vp_y;
  l.confidence = m.confidence;
  l.ms = m.ms;
  l.why = m.why;
  return l;
}

std::optional<msg::Vision> FromLcm(const idog_lcm::vision_t& l) {
  if (l.deviation < -1 || l.deviation > 255) return std::nullopt;
  msg::Vision m;
  m.t_us = l.t_us;
  m.frame = l.frame;
  m.found = l.found;
  if (l.deviation >= 0) m.deviation = l.deviation;
  m.vp_x = l.vp_x;
  m.vp_y = l.vp_y;
  m.confidence = l.confidence;
  m.ms = l.ms;
  m.why = l.why;
  return m;
}

idog_lcm::scan_t ToLcm(const msg::Scan& m) {
  idog_lcm::scan_t l;
  l.t_us = m.t_us;
  l.seq = m.seq;
  l.first_step = static_cast<std::int16_t>(m.first_step);
  l.front_step = static_cast<std::int16_t>(m.front_step);
  l.steps_per_revolution = static_cast<std::int16_t>(m.steps_per_revolution);
  l.min_range_mm = static_cast<std::int16_t>(m.min_range_mm);
  l.max_range_mm = static_cast<std::int16_t>(m.max_range_mm);
  l.count = static_cast<std::int32_t>(m.ranges_mm.size());
  l.ranges_mm.reserve(m.ranges_mm.size());
  for (std::uint16_t r : m.ranges_mm) l.ranges_mm.push_back(static_cast<std::int16_t>(r & 0x7fff));
  return l;
}

std::optional<msg::Scan> FromLcm(const idog_lcm::scan_t& l) {
  if (l.count != static_cast<std::int32_t>(l.ranges_mm.size()) || l.steps_per_revolution <= 0)
    return std::nullopt;
  msg::Scan m;
  m.t_us = l.t_us;
  m.seq = l.seq;
  m.first_step = l.first_step;
  m.front_step = l.front_step;
  m.steps_per_revolution = l.steps_per_revolution;
  m.min_range_mm = l.min_range_mm;
  m.max_range_mm = l.max_range_mm;
  m.ranges_mm.reserve(l.ranges_mm.size());
  for (std::int16_t r : l.ranges_mm) {
    if (r < 0) return std::nullopt;
    m.ranges_mm.push_back(static_cast<std::uint16_t>(r));
  }
  return m;
}

idog_lcm::obstacles_t ToLcm(const msg::Obstacles& m) {
  idog_lcm::obstacles_t l;
  l.t_us = m.t_us;
  l.seq = m.seq;
  l.count = static_cast<std::int32_t>(m.points.size());
  for (const auto& p : m.points) {
    l.x_m.push_back(static_cast<float>(p.x));
    l.y_m.push_back(static_cast<float>(p.y));
  }
  return l;
}

std::optional<msg::Obstacles> FromLcm(const idog_lcm::obstacles_t& l) {
  if (l.count != static_cast<std::int32_t>(l.x_m.size()) ||
      l.count != static_cast<std::int32_t>(l.y_m.size()))
    return std::nullopt;
  msg::Obstacles m;
  m.t_us = l.t_us;
  m.seq = l.seq;
  for (std::size_t i = 0; i < l.x_m.size(); ++i) m.points.emplace_back(l.x_m[i], l.y_m[i]);
  return m;
}

idog_lcm::drive_t ToLcm(const msg::Drive& m) {
  idog_lcm::drive_t l;
  l.t_us = m.t_us;
  l.kind = m.command.kind == nav::DriveCommand::Kind::kDirect ? 1 : 0;
  l.velocity_mm_s = m.command.velocity_mm_s;
  l.radius_mm = m.command.radius_mm;
  l.right_mm_s = m.command.right_mm_s;
  l.left_mm_s = m.command.left_mm_s;
  l.manual = m.manual;
  return l;
}

std::optional<msg::Drive> FromLcm(const idog_lcm::drive_t& l) {
  // The Create's limits (OI spec): anything beyond them is not a command we could have sent.
  auto in = [](int v, int lim) { return v >= -lim && v <= lim; };
  if (l.kind != 0 && l.kind != 1) return std::nullopt;
  if (!in(l.velocity_mm_s, 500) || !in(l.right_mm_s, 500) || !in(l.left_mm_s, 500))
    return std::nullopt;
  if (!(l.radius_mm == nav::kRadiusStraight || l.radius_mm == 32767 || in(l.radius_mm, 2000)))
    return std::nullopt;
  msg::Drive m;
  m.t_us = l.t_us;
  m.command.kind = l.kind == 1 ? nav::DriveCommand::Kind::kDirect : nav::DriveCommand::Kind::kDrive;
  m.command.velocity_mm_s = l.velocity_mm_s;
  m.command.radius_mm = l.radius_mm;
  m.command.right_mm_s = l.right_mm_s;
  m.command.left_mm_s = l.left_mm_s;
  m.manual = l.manual;
  return m;
}

idog_lcm::base_t ToLcm(const msg::Base& m) {
  idog_lcm::base_t l;
  l.t_us = m.t_us;
  l.ready = m.ready;
  l.bump = m.bump;
  l.cliff = m.cliff;
  l.wheel_drop = m.wheel_drop;
  l.battery_percent = static_cast<std::int8_t>(m.battery_percent ? *m.battery_percent : -1);
  l.x_m = m.x_m;
  l.y_m = m.y_m;
  l.yaw_rad = m.yaw_rad;
  l.sim_time_s = m.sim_time_s;
  l.simulated = m.simulated;
  l.world_known = m.world_known;
  l.world_x_m = m.world_x_m;
  l.world_y_m = m.world_y_m;
  l.world_yaw_rad = m.world_yaw_rad;
  return l;
}

std::optional<msg::Base> FromLcm(const idog_lcm::base_t& l) {
  if (l.battery_percent < -1 || l.battery_percent > 100) return std::nullopt;
  msg::Base m;
  m.t_us = l.t_us;
  m.ready = l.ready;
  m.bump = l.bump;
  m.cliff = l.cliff;
  m.wheel_drop = l.wheel_drop;
  if (l.battery_percent >= 0) m.battery_percent = l.battery_percent;
  m.x_m = l.x_m;
  m.y_m = l.y_m;
  m.yaw_rad = l.yaw_rad;
  m.sim_time_s = l.sim_time_s;
  m.simulated = l.simulated;
  // Only a simulated base knows where it truly is.
  m.world_known = l.world_known && l.simulated;
  m.world_x_m = l.world_x_m;
  m.world_y_m = l.world_y_m;
  m.world_yaw_rad = l.world_yaw_rad;
  return m;
}

idog_lcm::destination_t ToLcm(const msg::Destination& m) {
  idog_lcm::destination_t l;
  l.t_us = m.t_us;
  l.place = m.place;
  l.source = m.source;
  return l;
}

std::optional<msg::Destination> FromLcm(const idog_lcm::destination_t& l) {
  // A place's name is at most 80 characters (app/places.cpp); a source is a word.
  if (l.place.size() > 80 || l.source.size() > 64) return std::nullopt;
  if (l.place.find('\0') != std::string::npos) return std::nullopt;
  return msg::Destination{l.t_us, l.place, l.source};
}

idog_lcm::localization_t ToLcm(const msg::Localization& m) {
  idog_lcm::localization_t l;
  l.t_us = m.t_us;
  l.converged = m.converged;
  l.x_m = m.x_m;
  l.y_m = m.y_m;
  l.yaw_rad = m.yaw_rad;
  l.std_xy_m = m.std_xy_m;
  l.std_yaw_rad = m.std_yaw_rad;
  l.fit = m.fit;
  l.particles = m.particles;
  return l;
}

std::optional<msg::Localization> FromLcm(const idog_lcm::localization_t& l) {
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(l.x_m) || !finite(l.y_m) || !finite(l.yaw_rad) || !finite(l.std_xy_m) ||
      !finite(l.std_yaw_rad) || !(l.fit >= 0 && l.fit <= 1) || l.particles < 0) {
    return std::nullopt;
  }
  msg::Localization m;
  m.t_us = l.t_us;
  m.converged = l.converged;
  m.x_m = l.x_m;
  m.y_m = l.y_m;
  m.yaw_rad = l.yaw_rad;
  m.std_xy_m = l.std_xy_m;
  m.std_yaw_rad = l.std_yaw_rad;
  m.fit = l.fit;
  m.particles = l.particles;
  return m;
}

idog_lcm::user_t ToLcm(const msg::User& m) {
  idog_lcm::user_t l;
  l.t_us = m.t_us;
  l.kind = m.kind == msg::User::Kind::kManual ? 1 : 0;
  l.action = access::ToString(m.action);
  l.direction = msg::ToString(m.direction);
  l.source = m.source;
  return l;
}

std::optional<msg::User> FromLcm(const idog_lcm::user_t& l) {
  msg::User m;
  m.t_us = l.t_us;
  if (l.kind != 0 && l.kind != 1) return std::nullopt;
  m.kind = l.kind == 1 ? msg::User::Kind::kManual : msg::User::Kind::kAction;
  const auto a = access::ParseUserAction(l.action);
  const auto d =
      ByName<msg::User::Direction, static_cast<int>(msg::User::Direction::kRight)>(l.direction);
  if (!a || !d) return std::nullopt;
  m.action = *a;
  m.direction = *d;
  m.source = l.source;
  return m;
}

idog_lcm::status_t ToLcm(const msg::Status& m) {
  idog_lcm::status_t l;
  l.t_us = m.t_us;
  l.state = nav::ToString(m.state);
  l.reason = m.reason ? nav::ToString(*m.reason) : "";
  l.has_transition = m.transition.has_value();
  l.transition_ns = m.transition ? m.transition->at.count() : 0;
  l.from_state = m.transition ? nav::ToString(m.transition->from) : "";
  l.to_state = m.transition ? nav::ToString(m.transition->to) : "";
  l.transition_reason = m.transition ? nav::ToString(m.transition->reason) : "";
  l.set_speed_mps = m.set_speed_mps;
  l.speed_mps = m.speed_mps;
  l.heading_error_rad = m.heading_error_rad;
  l.curvature_per_m = m.curvature_per_m;
  l.envelope_points = m.envelope_points;
  l.single_file = m.single_file;
  return l;
}

std::optional<msg::Status> FromLcm(const idog_lcm::status_t& l) {
  msg::Status m;
  m.t_us = l.t_us;
  const auto state = State(l.state);
  if (!state) return std::nullopt;
  m.state = *state;
  if (!l.reason.empty()) {
    m.reason = Reason(l.reason);
    if (!m.reason) return std::nullopt;
  }
  if (l.has_transition) {
    const auto from = State(l.from_state), to = State(l.to_state);
    const auto why = Reason(l.transition_reason);
    if (!from || !to || !why) return std::nullopt;
    m.transition =
        nav::GuideTransition{std::chrono::nanoseconds(l.transition_ns), *from, *to, *why};
  }
  m.set_speed_mps = l.set_speed_mps;
  m.speed_mps = l.speed_mps;
  m.heading_error_rad = l.heading_error_rad;
  m.curvature_per_m = l.curvature_per_m;
  m.envelope_points = l.envelope_points;
  m.single_file = l.single_file;
  return m;
}

idog_lcm::speech_t ToLcm(const msg::Speech& m) {
  idog_lcm::speech_t l;
  l.t_us = m.t_us;
  l.kind = m.kind == msg::Speech::Kind::kEarcon ? 1 : 0;
  l.text = m.announcement.text;
  l.priority = static_cast<std::int8_t>(m.announcement.priority);
  l.topic = m.announcement.topic;
  l.earcon = m.kind == msg::Speech::Kind::kEarcon ? m.earcon : m.announcement.earcon;
  return l;
}

std::optional<msg::Speech> FromLcm(const idog_lcm::speech_t& l) {
  if ((l.kind != 0 && l.kind != 1) || l.priority < 0 || l.priority > 2) return std::nullopt;
  msg::Speech m;
  m.t_us = l.t_us;
  m.kind = l.kind == 1 ? msg::Speech::Kind::kEarcon : msg::Speech::Kind::kSay;
  if (m.kind == msg::Speech::Kind::kEarcon) {
    m.earcon = l.earcon;
  } else {
    m.announcement.text = l.text;
    m.announcement.priority = static_cast<access::Priority>(l.priority);
    m.announcement.topic = l.topic;
    m.announcement.earcon = l.earcon;
  }
  return m;
}

idog_lcm::haptic_t ToLcm(const msg::Haptic& m) {
  idog_lcm::haptic_t l;
  l.t_us = m.t_us;
  l.cue = access::ToString(m.cue);
  return l;
}

std::optional<msg::Haptic> FromLcm(const idog_lcm::haptic_t& l) {
  const auto cue =
      ByName<access::HapticCue, static_cast<int>(access::HapticCue::kFollowBehind)>(l.cue);
  if (!cue) return std::nullopt;
  return msg::Haptic{l.t_us, *cue};
}

idog_lcm::handle_t ToLcm(const msg::Handle& m) {
  idog_lcm::handle_t l;
  l.t_us = m.t_us;
  l.connected = m.connected;
  l.device = m.device;
  return l;
}

std::optional<msg::Handle> FromLcm(const idog_lcm::handle_t& l) {
  return msg::Handle{l.t_us, l.connected != 0, l.device};
}

idog_lcm::event_t ToLcm(const msg::Event& m) {
  idog_lcm::event_t l;
  l.t_us = m.t_us;
  l.module = m.module;
  l.text = m.text;
  l.level = static_cast<std::int8_t>(m.level);
  return l;
}

std::optional<msg::Event> FromLcm(const idog_lcm::event_t& l) {
  // A priority out of journald's range is a line from something else: refused.
  if (l.level < static_cast<std::int8_t>(LogLevel::kCritical) ||
      l.level > static_cast<std::int8_t>(LogLevel::kDebug)) {
    return std::nullopt;
  }
  return msg::Event{l.t_us, l.module, l.text, static_cast<LogLevel>(l.level)};
}

idog_lcm::tune_t ToLcm(const msg::Tune& m) {
  idog_lcm::tune_t l;
  l.t_us = m.t_us;
  l.name = m.name;
  l.value = m.value;
  l.source = m.source;
  return l;
}

std::optional<msg::Tune> FromLcm(const idog_lcm::tune_t& l) {
  if (!std::isfinite(l.value)) return std::nullopt;  // The controller checks the range.
  return msg::Tune{l.t_us, l.name, l.value, l.source};
}

}  // namespace idog::app::lcmbus
