// report.html: one self-contained page per run folder (figures and sample frames embedded as
// data URIs, inline CSS, no script, no external resource), rebuilt from the folder's files so it
// can be written for any run folder, old or new. The same folder always gives the same bytes.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "report/plots.h"

namespace ratsim {

// Text safe inside HTML elements and quoted attributes (& < > " ').
std::string HtmlEscape(const std::string& text);
// Standard base64 with padding.
std::string Base64(const std::string& bytes);
// An <img> whose source is the file's bytes as a data URI (PNG or JPEG by extension).
std::string HtmlImage(const std::filesystem::path& file, const std::string& alt);

// The page for a run read by plots::ReadRunFolder; `figures` are the PNGs to embed (from
// plots::WriteRunPlots), `extra_html` is appended before the metrics (e.g. a sweep section).
// used_samples (if given) collects the live run's samples/<frame>.jpg files the page embeds.
std::string RunReportHtml(const plots::RunData& run,
                          const std::vector<std::filesystem::path>& figures,
                          const std::string& extra_html = "",
                          std::set<std::filesystem::path>* used_samples = nullptr);

// A frame downscaled to at most 320 px wide, as JPEG bytes (quality 85): the page's sample frames
// ("" for an empty image).
std::string ThumbnailJpeg(const cv::Mat& bgr);

// Writes the sweep figures of trials_csv (plots::WriteSweepPlots) into out_dir and returns a
// <section> with them and a table of the trials, for any HTML page.
std::string SweepHtmlSection(const std::filesystem::path& trials_csv,
                             const std::filesystem::path& out_dir);

// Rewrites run_folder/plots/ and run_folder/report.html. A trials.csv in the folder adds the
// sweep section (and is enough on its own: a sweep folder needs no frames.csv). Throws
// InputError when the folder is neither a run nor a sweep folder (by its marker) or its files
// are missing or malformed; returns the path of report.html.
std::filesystem::path WriteRunReport(const std::filesystem::path& run_folder);
// The same without the marker check, for a folder still being written (not yet marked).
std::filesystem::path WriteReportFiles(const std::filesystem::path& run_folder);

}  // namespace ratsim
