// Errors and exit codes shared by the library and the command-line tools.
//
// InputError  : the user's data is wrong (a file, a field, a frame). Exit code 2.
//               what() reads "FILE:FIELD: message", FIELD being a JSON pointer,
//               a frame, or empty when the whole file is at fault.
// OverBudgetError (memory_budget.h): an InputError whose input would need more memory
//               than the job may use. Exit code 4.
// InternalError: a bug or an environment fault (disk full, ...). Exit code 3.
#pragma once

#include <stdexcept>
#include <string>

namespace skelseg {

enum ExitCode : int {
  kExitOk = 0,
  kExitRegression = 1,  // a check ran and failed (regression runs)
  kExitBadInput = 2,
  kExitInternal = 3,
  kExitOverBudget = 4,  // the job would need more memory than its budget (memory_budget.h)
};

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string field, std::string message)
      : std::runtime_error(compose(file, field, message)),
        file_(std::move(file)), field_(std::move(field)), message_(std::move(message)) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  static std::string compose(const std::string& file, const std::string& field,
                             const std::string& message) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (!field.empty()) s += ":" + field;
    return s + ": " + message;
  }
  std::string file_, field_, message_;
};

class InternalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Stages read their options without knowing the config file's name and name it
// "config" in errors; whoever knows the real name runs them through this.
template <class F>
auto with_config_file(const std::string& config_file, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    if (e.file() != "config") throw;
    throw InputError(config_file, e.field(), e.message());
  }
}

}  // namespace skelseg
