#include "skelseg/core/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <ctime>
#include <mutex>

namespace skelseg {

namespace {
struct LogState {
  std::mutex mutex;
  LogFormat format = LogFormat::kHuman;
  LogLevel level = LogLevel::kInfo;
  std::shared_ptr<spdlog::logger> human;
};
LogState& state() {
  static LogState s;
  return s;
}

std::string utc_now() {
  auto now = std::chrono::system_clock::now();
  std::time_t t = std::chrono::system_clock::to_time_t(now);
  auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

const char* level_name(LogLevel l) {
  switch (l) {
    case LogLevel::kDebug: return "debug";
    case LogLevel::kInfo: return "info";
    case LogLevel::kWarn: return "warn";
    case LogLevel::kError: return "error";
  }
  return "info";
}
}  // namespace

void setup_logging(LogFormat format, LogLevel level) {
  LogState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.format = format;
  s.level = level;
  if (!s.human) {
    s.human = spdlog::stderr_color_mt("skelseg");
    s.human->set_pattern("%H:%M:%S.%e %^%-5l%$ %v");
    s.human->set_level(spdlog::level::debug);
  }
}

LogFormat log_format() { return state().format; }

bool parse_log_format(const std::string& text, LogFormat* format) {
  if (text == "human") *format = LogFormat::kHuman;
  else if (text == "json") *format = LogFormat::kJson;
  else return false;
  return true;
}

bool parse_log_level(const std::string& text, LogLevel* level) {
  if (text == "debug") *level = LogLevel::kDebug;
  else if (text == "info") *level = LogLevel::kInfo;
  else if (text == "warn") *level = LogLevel::kWarn;
  else if (text == "error") *level = LogLevel::kError;
  else return false;
  return true;
}

void log_event(LogLevel level, const std::string& event, const std::string& message,
               const nlohmann::json& fields) {
  LogState& s = state();
  if (static_cast<int>(level) < static_cast<int>(s.level)) return;
  if (s.format == LogFormat::kJson) {
    nlohmann::json line = {{"time", utc_now()}, {"level", level_name(level)}, {"event", event},
                           {"msg", message}};
    if (fields.is_object())
      for (auto it = fields.begin(); it != fields.end(); ++it) line[it.key()] = it.value();
    std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    std::lock_guard<std::mutex> lock(s.mutex);
    std::fwrite(text.data(), 1, text.size(), stderr);
    std::fflush(stderr);
    return;
  }
  std::string text = message;
  if (fields.is_object() && !fields.empty()) {
    text += " (";
    bool first = true;
    for (auto it = fields.begin(); it != fields.end(); ++it) {
      if (!first) text += " ";
      first = false;
      text += it.key() + "=" +
              (it.value().is_string() ? it.value().get<std::string>() : it.value().dump());
    }
    text += ")";
  }
  if (!s.human) setup_logging(s.format, s.level);
  switch (level) {
    case LogLevel::kDebug: s.human->debug(text); break;
    case LogLevel::kInfo: s.human->info(text); break;
    case LogLevel::kWarn: s.human->warn(text); break;
    case LogLevel::kError: s.human->error(text); break;
  }
}

}  // namespace skelseg
