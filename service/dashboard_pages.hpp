#pragma once
// The dashboard's pages, embedded in the binary (service/dashboard_pages.cpp): two HTML
// skeletons, one style sheet and one script that draws everything from the JSON API
// (service/dashboard_api.hpp), plots included (inline SVG). Nothing is loaded from anywhere
// else: no CDN, no web font, no file from disk.
#include <string_view>

namespace quadtune {

/// "/": the queue (status, progress bar, best L, ETA, worker, attempts), polled every 2 s.
std::string_view queue_page_html();
/// "/jobs/N": convergence plot, scenarios, gains, validation, log, downloads.
std::string_view job_page_html();
/// "/static/dashboard.css"
std::string_view dashboard_css();
/// "/static/dashboard.js"
std::string_view dashboard_js();

}  // namespace quadtune
