// Logging for the tools: human lines on a terminal, or JSON lines (one object per
// line, machine-parsable) with --log-format json. Everything goes to stderr; stdout
// is kept for results (output paths).
//
// log_event: an event with a name and fields. Human form: "message (k=v ...)".
// JSON form: {"time": ISO-8601 UTC, "level": ..., "event": name, "msg": message, fields...}.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace skelseg {

enum class LogFormat { kHuman, kJson };
enum class LogLevel { kDebug, kInfo, kWarn, kError };

void setup_logging(LogFormat format, LogLevel level);
LogFormat log_format();
bool parse_log_format(const std::string& text, LogFormat* format);
bool parse_log_level(const std::string& text, LogLevel* level);

void log_event(LogLevel level, const std::string& event, const std::string& message,
               const nlohmann::json& fields = nlohmann::json::object());

inline void log_info(const std::string& event, const std::string& message,
                     const nlohmann::json& fields = nlohmann::json::object()) {
  log_event(LogLevel::kInfo, event, message, fields);
}
inline void log_warn(const std::string& event, const std::string& message,
                     const nlohmann::json& fields = nlohmann::json::object()) {
  log_event(LogLevel::kWarn, event, message, fields);
}
inline void log_error(const std::string& event, const std::string& message,
                      const nlohmann::json& fields = nlohmann::json::object()) {
  log_event(LogLevel::kError, event, message, fields);
}

}  // namespace skelseg
