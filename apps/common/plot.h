// Plots through gnuplot (pngcairo). A missing gnuplot is a warning, not a
// failure: the CSVs stay the result and the plots are a view of them.
#ifndef ACTIVECAL_APPS_COMMON_PLOT_H_
#define ACTIVECAL_APPS_COMMON_PLOT_H_

#include <string>
#include <vector>

namespace activecal::app {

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

// The gnuplot program to use: $ACTIVECAL_GNUPLOT when set (tests point it at
// a missing file), else "gnuplot" on PATH. Empty when none is usable.
std::string FindGnuplot();

// Writes the plot; returns an empty string on success, else a warning.
std::string WritePlot(const Plot& plot, const std::string& gnuplot);

// Runs a whole gnuplot script (which sets its own terminal and output) that
// draws `png`; the script is kept only when gnuplot fails (beside the log).
// Returns an empty string on success, else a warning. For figures that Plot
// does not cover (3-D views, histograms).
std::string RunGnuplot(const std::string& script, const std::string& png, const std::string& gnuplot);

// `s` quoted for a gnuplot script.
std::string GnuplotQuote(const std::string& s);

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_PLOT_H_
