// One request to `skelseg annotate`'s HTTP API (issue 25; docs/annotate-api.md).
//
// In : the session (annotate_session.h), the request (http_listener.h).
// Out: the reply. Routes (exact paths; nothing else is served, so no path a client sends
//      ever names a file):
//   GET  /, /annotate.js, /annotate.css   the page (annotate_web_files.h)
//   GET  /api/scan                        frames, colour camera, templates, the saved annotations
//   GET  /api/frame/N, /api/thumb/N        colour frame N as JPEG (full size; 160 px wide), cached
//   POST /api/node    {"clicks": [...]}    the node triangulated as `skelseg run` does, its
//                                          reprojection error per click, its pixel and
//                                          pixels per metre in every frame
//   POST /api/ground  {"clicks": [...]}    the ground plane fitted as `skelseg run` does, its
//                                          rms, inliers, and a grid on it drawn per frame
//   POST /api/save    annotations          checked by read_annotations and against the scan,
//                                          then written atomically over the annotations file
//   POST /api/run     annotations          queued for the live run (a newer request replaces
//                                          a pending one); 202
//   GET  /api/status                       the live run's state and its last result
//   GET  /api/result/NAME                  a file of the last live run's result folder
//                                          (report.html and the files it links to)
// Bad input is a 400 whose JSON body {"error": {"file", "field", "message", "text"}} says
// what and where, in the words `skelseg run` uses; an unknown path 404; a known path with
// the wrong method 405. Never a partial write: a rejected save leaves the file as it was.
#pragma once

#include "skelseg/annotate/annotate_session.h"
#include "skelseg/service/http_listener.h"

namespace skelseg {

HttpReply answer_annotate_request(AnnotateSession& session, const HttpRequest& request);

// Encodes frame `frame`'s thumbnail into the session's image cache (what GET
// /api/thumb/N serves), unless it is there: the server makes them all at startup.
void cache_thumbnail(AnnotateSession& session, size_t frame);

}  // namespace skelseg
