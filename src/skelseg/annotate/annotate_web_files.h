// The annotate page's files (web/annotate/: index.html, annotate.js, annotate.css),
// compiled into the binary by CMake (annotate_web_files.cpp.in), so that `skelseg
// annotate` serves them from any folder. Plain files: no framework, no build step,
// nothing fetched from the network.
//
// annotate_web_file(path): the file served at "/index.html", "/annotate.js" or
// "/annotate.css" with its content type; any other path is an InternalError (the
// router asks only for these).
#pragma once

#include <string>

namespace skelseg {

struct WebFile {
  std::string content_type;
  std::string bytes;
};

WebFile annotate_web_file(const std::string& path);

}  // namespace skelseg
