// The bus messages to and from the lcm-gen types, at the LCM boundary only. FromLcm returns
// nullopt when a field holds a value the message cannot (an unknown state or action name, a
// size that does not match): such a message is dropped as malformed, never half-used.
#pragma once

#include <optional>

#include "app/bus/messages.hpp"
#include "app/lcm/wire.hpp"
#include "idog_lcm/base_t.hpp"
#include "idog_lcm/destination_t.hpp"
#include "idog_lcm/drive_t.hpp"
#include "idog_lcm/event_t.hpp"
#include "idog_lcm/handle_t.hpp"
#include "idog_lcm/haptic_t.hpp"
#include "idog_lcm/localization_t.hpp"
#include "idog_lcm/obstacles_t.hpp"
#include "idog_lcm/scan_t.hpp"
#include "idog_lcm/speech_t.hpp"
#include "idog_lcm/status_t.hpp"
#include "idog_lcm/tune_t.hpp"
#include "idog_lcm/user_t.hpp"
#include "idog_lcm/vision_t.hpp"

namespace idog::app::lcmbus {

using F = WireField;

// The lcm-gen type of each bus message, and its wire layout in schema order (app/lcm/wire.hpp;
// booleans are kI8). tests/app/lcm_wire_test.cpp checks each against lcm-gen's encoding.
template <class M>
struct LcmType;
template <>
struct LcmType<msg::Vision> {
  using type = idog_lcm::vision_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI64, F::kI8,  F::kI16,   F::kF64,
                                          F::kF64, F::kF64, F::kF64, F::kString};
};
template <>
struct LcmType<msg::Scan> {
  using type = idog_lcm::scan_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI64, F::kI16,   F::kI16,    F::kI16,
                                          F::kI16, F::kI16, F::kCount, F::kArray16};
};
template <>
struct LcmType<msg::Obstacles> {
  using type = idog_lcm::obstacles_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI64, F::kCount, F::kArray32, F::kArray32};
};
template <>
struct LcmType<msg::Drive> {
  using type = idog_lcm::drive_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI8,  F::kI16, F::kI16,
                                          F::kI16, F::kI16, F::kI8};
};
template <>
struct LcmType<msg::Base> {
  using type = idog_lcm::base_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI8,  F::kI8,  F::kI8,  F::kI8,
                                          F::kI8,  F::kF64, F::kF64, F::kF64, F::kF64,
                                          F::kI8,  F::kI8,  F::kF64, F::kF64, F::kF64};
};
template <>
struct LcmType<msg::Destination> {
  using type = idog_lcm::destination_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kString, F::kString};
};
template <>
struct LcmType<msg::Localization> {
  using type = idog_lcm::localization_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI8,  F::kF64, F::kF64, F::kF64,
                                          F::kF64, F::kF64, F::kF64, F::kI32};
};
template <>
struct LcmType<msg::User> {
  using type = idog_lcm::user_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI8, F::kString, F::kString, F::kString};
};
template <>
struct LcmType<msg::Status> {
  using type = idog_lcm::status_t;
  static constexpr WireField kLayout[] = {F::kI64,    F::kString, F::kString, F::kI8,  F::kI64,
                                          F::kString, F::kString, F::kString, F::kF64, F::kF64,
                                          F::kF64,    F::kF64,    F::kI32,    F::kI8};
};
template <>
struct LcmType<msg::Speech> {
  using type = idog_lcm::speech_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI8,     F::kString,
                                          F::kI8,  F::kString, F::kString};
};
template <>
struct LcmType<msg::Haptic> {
  using type = idog_lcm::haptic_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kString};
};
template <>
struct LcmType<msg::Handle> {
  using type = idog_lcm::handle_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kI8, F::kString};
};
template <>
struct LcmType<msg::Event> {
  using type = idog_lcm::event_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kString, F::kString, F::kI8};
};

template <>
struct LcmType<msg::Tune> {
  using type = idog_lcm::tune_t;
  static constexpr WireField kLayout[] = {F::kI64, F::kString, F::kF64, F::kString};
};

idog_lcm::vision_t ToLcm(const msg::Vision& m);
idog_lcm::scan_t ToLcm(const msg::Scan& m);
idog_lcm::obstacles_t ToLcm(const msg::Obstacles& m);
idog_lcm::drive_t ToLcm(const msg::Drive& m);
idog_lcm::base_t ToLcm(const msg::Base& m);
idog_lcm::user_t ToLcm(const msg::User& m);
idog_lcm::status_t ToLcm(const msg::Status& m);
idog_lcm::speech_t ToLcm(const msg::Speech& m);
idog_lcm::haptic_t ToLcm(const msg::Haptic& m);
idog_lcm::handle_t ToLcm(const msg::Handle& m);
idog_lcm::event_t ToLcm(const msg::Event& m);
idog_lcm::tune_t ToLcm(const msg::Tune& m);
idog_lcm::localization_t ToLcm(const msg::Localization& m);
idog_lcm::destination_t ToLcm(const msg::Destination& m);

std::optional<msg::Vision> FromLcm(const idog_lcm::vision_t& m);
std::optional<msg::Scan> FromLcm(const idog_lcm::scan_t& m);
std::optional<msg::Obstacles> FromLcm(const idog_lcm::obstacles_t& m);
std::optional<msg::Drive> FromLcm(const idog_lcm::drive_t& m);
std::optional<msg::Base> FromLcm(const idog_lcm::base_t& m);
std::optional<msg::User> FromLcm(const idog_lcm::user_t& m);
std::optional<msg::Status> FromLcm(const idog_lcm::status_t& m);
std::optional<msg::Speech> FromLcm(const idog_lcm::speech_t& m);
std::optional<msg::Haptic> FromLcm(const idog_lcm::haptic_t& m);
std::optional<msg::Handle> FromLcm(const idog_lcm::handle_t& m);
std::optional<msg::Event> FromLcm(const idog_lcm::event_t& m);
std::optional<msg::Tune> FromLcm(const idog_lcm::tune_t& m);
std::optional<msg::Localization> FromLcm(const idog_lcm::localization_t& m);
std::optional<msg::Destination> FromLcm(const idog_lcm::destination_t& m);

}  // namespace idog::app::lcmbus
