// report.html (estimation/report/report.h): the calibration report as one page
// that opens in any browser. Self-contained: the CSS is inline, there is no
// script and nothing from the network; the figures and overlays are the PNGs
// beside it, linked by relative paths, and only those written whole are
// linked. Top to bottom: the verdict, the answer (hand-eye, intrinsics,
// stations, reprojection, each with its sigma and units), the pictures, the
// images that stand out and every overlay, then the details (every sigma,
// seeds, warnings, files).
#ifndef ACTIVECAL_ESTIMATION_REPORT_REPORT_HTML_H_
#define ACTIVECAL_ESTIMATION_REPORT_REPORT_HTML_H_

#include <string>
#include <utility>
#include <vector>

#include "estimation/report/plot.h"
#include "estimation/report/report.h"
#include "estimation/report/report_model.h"

namespace activecal::report {

struct HtmlPage {
  const ReportInput* input = nullptr;
  const ReportModel* model = nullptr;
  std::vector<FigureSpec> figures;                 // drawn, in page order
  std::vector<std::pair<int, std::string>> overlays;  // observation, file
  std::vector<std::string> files;                  // other files to link (report.md, cameras.ply)
  std::vector<std::string> warnings;
};

std::string ReportHtml(const HtmlPage& page);

// `s` as HTML text or attribute value: & < > " ' escaped, control
// characters but tab and newline dropped.
std::string HtmlEscape(const std::string& s);

}  // namespace activecal::report

#endif  // ACTIVECAL_ESTIMATION_REPORT_REPORT_HTML_H_
