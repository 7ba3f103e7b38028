// Reads annotations.json (skelseg-annotations/1, FORMATS.md section 2, exactly) and
// checks it against a scan.
//
// read_annotations
//   In : the file. Out: Annotations with the skeleton tree (a template's, or the
//   inline one) and nodes parallel to tree.names; pixels in colour-image coordinates,
//   positions in world metres, radii in metres. Each Click.source and
//   NodeAnnotation.source is "FILE:/json/pointer" (FILE as given by the caller).
//   Decisions:
//   - ground: exactly one of clicks / points / plane; giving several is an error
//     (which one the person meant is ambiguous). clicks and points need 3 or more;
//     a plane is 4 finite numbers with a non-zero normal and is returned scaled to a
//     unit normal (same plane).
//   - skeleton: exactly one of "template" and "tree"; "nodes" is required. Node names
//     must match the tree's exactly: an unknown name is reported first (with the
//     closest missing name as a suggestion), then a missing one.
//   - a node needs clicks or position (or both: position wins downstream, but both are
//     checked). clicks: 2 or more, in at least 2 different frames. radius: optional,
//     finite and > 0. A JSON null counts as absent.
//   - unknown fields are errors at every level.
//
// check_annotations_against_scan
//   Every click (ground and nodes) names a frame of the scan (0-based index into
//   scan.frames) and a pixel inside that scan's colour image (color_intrinsics);
//   else an InputError naming the annotations file and the click's pointer.
#pragma once

#include <filesystem>

#include "skelseg/core/annotations.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/core/scan.h"

namespace skelseg {

Annotations read_annotations(const std::filesystem::path& file);
// The same for a document already parsed (the annotate page's save and run requests);
// `file` is the name errors and sources give.
Annotations read_annotations(const nlohmann::json& doc, const std::filesystem::path& file);

// A list of clicks ({"frame": F, "pixel": [x, y]}, nothing else) of at least `at_least`
// (else an InputError at j saying `why`), as read_annotations reads them: for readers of
// partial annotations (the annotate page's requests).
std::vector<Click> read_clicks(const JsonRef& j, size_t at_least, const char* why);

void check_annotations_against_scan(const Annotations& annotations, const Scan& scan);

}  // namespace skelseg
