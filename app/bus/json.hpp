// Every bus message as JSON: the recorder's lines (`idog run --record DIR`) and the log.
#pragma once

#include <nlohmann/json.hpp>

#include "app/bus/messages.hpp"

namespace idog::app::msg {

nlohmann::json ToJson(const Vision& m);
nlohmann::json ToJson(const Scan& m);
nlohmann::json ToJson(const Obstacles& m);
nlohmann::json ToJson(const Drive& m);
nlohmann::json ToJson(const Base& m);
nlohmann::json ToJson(const User& m);
nlohmann::json ToJson(const Status& m);
nlohmann::json ToJson(const Speech& m);
nlohmann::json ToJson(const Haptic& m);
nlohmann::json ToJson(const Handle& m);
nlohmann::json ToJson(const Event& m);

const char* ToString(User::Direction d);

}  // namespace idog::app::msg
