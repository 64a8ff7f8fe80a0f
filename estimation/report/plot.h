// Plots through gnuplot (pngcairo). A missing gnuplot is a warning, not a
// failure: the CSVs stay the result and the plots are a view of them.
//
// Every figure is drawn into a scratch folder, checked to be a complete PNG
// of the size asked for, and only then written into place through
// WriteFileAtomically (estimation/dataset/dataset_io.h), so a reader never
// meets a half-drawn or empty figure under the final name. gnuplot is run
// without a shell, and every string a script quotes is single-quoted (gnuplot
// runs `backquoted` text inside double quotes as a shell command).
#ifndef ACTIVECAL_ESTIMATION_REPORT_PLOT_H_
#define ACTIVECAL_ESTIMATION_REPORT_PLOT_H_

#include <functional>
#include <string>
#include <vector>

#include "geometry/status.h"

namespace activecal::report {

struct PlotSeries {
  std::string title;               // legend entry
  std::vector<double> x, y;
  bool points_only = false;        // a scatter instead of a line
};

// A shaded range behind series `series` (e.g. its 10-90 % band), in its
// colour; low and high have the size of that series' x.
struct PlotBand {
  size_t series = 0;
  std::string title;               // legend entry
  std::vector<double> low, high;
};

struct Plot {
  std::string path;                // output PNG
  std::string title;
  std::string x_label, y_label;    // with units, e.g. "pixel noise sigma (px)"
  bool log_x = false, log_y = false;
  std::vector<PlotSeries> series;
  std::vector<PlotBand> bands;     // drawn first, behind every line
};

// One figure as a gnuplot program draws it. DrawFigures sets the terminal
// (pngcairo, width x height), the output, the title and the axis labels from
// these fields, so what a test reads here is what the picture shows;
// `commands` holds the rest (data blocks, ranges, the plot command). Every
// entry of `legend` is the title of one plotted element (`title 'entry'`):
// a colour that carries meaning has its entry.
struct FigureSpec {
  std::string file;                // e.g. "scene_top.png", relative to the output folder
  std::string title;
  std::string x_label, y_label;    // with units, e.g. "residual (px)"
  std::string z_label;             // 3-D figures only
  std::vector<std::string> legend;
  std::string caption;             // one sentence for a page that shows it
  int width = 900, height = 600;   // pixels
  std::string commands;
};

// The gnuplot program to use: $ACTIVECAL_GNUPLOT when set (tests point it at
// a missing file), else "gnuplot" on PATH. Empty when none is usable.
std::string FindGnuplot();

// Draws every figure into `dir` (file names from FigureSpec::file), in one
// gnuplot process when all succeed (its start-up dominates a small figure's
// time), else one process per figure to tell which failed. Returns one entry
// per figure: empty when written, else a warning (the figure is then absent).
// gnuplot is ended as soon as `should_stop` (may be empty) returns true, as
// the programs' interrupt asks (child_process.h).
std::vector<std::string> DrawFigures(const std::vector<FigureSpec>& figures, const std::string& dir,
                                     const std::string& gnuplot,
                                     const std::function<bool()>& should_stop = {});

// Writes the plot; returns an empty string on success, else a warning.
std::string WritePlot(const Plot& plot, const std::string& gnuplot, const std::function<bool()>& should_stop = {});

// `s` as a gnuplot string literal: single-quoted (no backslash escapes, no
// command substitution), quotes doubled, control characters as spaces.
std::string GnuplotQuote(const std::string& s);

// A number as gnuplot data or commands read it: shortest round-trip form,
// "NaN" for a non-finite value (gnuplot skips it).
std::string GnuplotNumber(double v);

// Whether `bytes` is a whole PNG file: the signature, an IHDR first, every
// chunk inside the file and IEND last. Fills the image size when asked.
Status CheckPng(const std::string& bytes, int* width = nullptr, int* height = nullptr);

}  // namespace activecal::report

#endif  // ACTIVECAL_ESTIMATION_REPORT_PLOT_H_
