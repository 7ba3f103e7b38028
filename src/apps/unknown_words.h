// The command line's unknown words named before CLI11 parses it (issue 26 item 3): CLI11
// reports the first thing it misses, so `skelseg frobnicate` said "A subcommand is
// required" and `skelseg run --bogus ...` "--annotations is required". Here the words
// are walked as CLI11 will: global options, then a subcommand (and farm's nested ones),
// then that subcommand's options (and its parents', which fall through).
//
// In : the configured top-level app (every subcommand and option added), argc/argv, the
//      program's name for the message ("skelseg", "skelsegd").
// Out: "" when every word is known; else one message naming the first unknown subcommand
//      or option, the nearest valid one when it is a likely typo (edit distance at most 2,
//      or a prefix), and for a subcommand the valid ones. The caller prints it and exits 2.
// Words after "--" and values of options that take one are not judged; "--opt=value" is
// judged by "--opt". Short options (-h) are left to CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "skelseg/core/edit_distance.h"

namespace skelseg {

namespace detail {

// The nearest of `valid` to `word` when it is a likely typo, else "".
inline std::string nearest(const std::string& word, const std::vector<std::string>& valid) {
  std::string best;
  size_t best_distance = 3;
  for (const std::string& v : valid) {
    const size_t d = v.rfind(word, 0) == 0 && word.size() >= 3 ? 1 : edit_distance(word, v);
    if (d < best_distance) best_distance = d, best = v;
  }
  return best;
}

inline const CLI::Option* find_long_option(const CLI::App* app, const std::string& name) {
  for (const CLI::App* a = app; a != nullptr; a = a->get_parent())
    for (const CLI::Option* o : a->get_options())
      for (const std::string& l : o->get_lnames())
        if (l == name) return o;
  return nullptr;
}

inline std::vector<std::string> long_options(const CLI::App* app) {
  std::vector<std::string> out = {"help"};
  for (const CLI::App* a = app; a != nullptr; a = a->get_parent())
    for (const CLI::Option* o : a->get_options())
      for (const std::string& l : o->get_lnames()) out.push_back(l);
  return out;
}

inline std::string where(const CLI::App* app, const std::string& program) {
  std::string path;
  for (const CLI::App* a = app; a != nullptr && a->get_parent() != nullptr; a = a->get_parent())
    path = a->get_name() + (path.empty() ? "" : " " + path);
  return path.empty() ? program : program + " " + path;
}

}  // namespace detail

inline std::string unknown_words(CLI::App& top, int argc, char** argv, const std::string& program) {
  const CLI::App* app = &top;
  bool expect_value = false;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") return "";
    if (expect_value) {
      expect_value = false;
      continue;
    }
    if (word.rfind("--", 0) == 0 && word.size() > 2) {
      const std::string name = word.substr(2, word.find('=') == std::string::npos ? std::string::npos : word.find('=') - 2);
      if (name == "help" || name == "help-all" || name == "version") return "";
      const CLI::Option* o = detail::find_long_option(app, name);
      if (o == nullptr) {
        std::string message = detail::where(app, program) + ": unknown option --" + name;
        const std::string near = detail::nearest(name, detail::long_options(app));
        if (!near.empty()) message += " (did you mean --" + near + "?)";
        return message;
      }
      expect_value = word.find('=') == std::string::npos && o->get_type_size_max() > 0;
      continue;
    }
    if (word.rfind("-", 0) == 0) continue;  // a short option: CLI11's
    std::vector<std::string> names;
    const CLI::App* next = nullptr;
    for (const CLI::App* s : app->get_subcommands([](const CLI::App*) { return true; })) {
      names.push_back(s->get_name());
      if (s->get_name() == word) next = s;
    }
    if (next != nullptr) {
      app = next;
      continue;
    }
    if (!names.empty() && app->get_require_subcommand_min() > 0) {
      std::string message = detail::where(app, program) + ": unknown subcommand \"" + word + "\"";
      const std::string near = detail::nearest(word, names);
      if (!near.empty()) message += " (did you mean \"" + near + "\"?)";
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      return message + "; the subcommands are: " + list;
    }
    // A positional value of the subcommand: CLI11 judges it.
  }
  return "";
}

}  // namespace skelseg
