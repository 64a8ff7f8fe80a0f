#include "apps/common/plot.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/common/child_process.h"
#include "apps/common/interrupt.h"

namespace activecal::app {

std::string GnuplotQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

namespace {
std::string Quote(const std::string& s) { return GnuplotQuote(s); }
}  // namespace

std::string FindGnuplot() {
  if (const char* env = std::getenv("ACTIVECAL_GNUPLOT")) {
    return std::filesystem::exists(env) ? std::string(env) : std::string();
  }
  return FindExecutable("gnuplot").empty() ? "" : "gnuplot";
}

std::string WritePlot(const Plot& plot, const std::string& gnuplot) {
  for (const PlotBand& b : plot.bands) {
    if (b.series >= plot.series.size()) return "plot " + plot.path + ": a band names a missing series";
  }
  if (gnuplot.empty()) return "gnuplot not found: " + plot.path + " not drawn (the CSVs hold the data)";
  const std::string data_path = plot.path + ".dat";
  {
    std::ofstream data(data_path);
    for (const PlotSeries& s : plot.series) {
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) data << s.x[i] << ' ' << s.y[i] << '\n';
      data << "\n\n";  // gnuplot data blocks, addressed by index
    }
    for (const PlotBand& b : plot.bands) {  // blocks after the series'
      const PlotSeries& s = plot.series[b.series];
      for (size_t i = 0; i < s.x.size() && i < b.low.size() && i < b.high.size(); ++i) {
        data << s.x[i] << ' ' << b.low[i] << ' ' << b.high[i] << '\n';
      }
      data << "\n\n";
    }
  }
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 noenhanced font 'Sans,11'\n"
     << "set output " << Quote(plot.path) << "\n"
     << "set title " << Quote(plot.title) << "\n"
     << "set xlabel " << Quote(plot.x_label) << "\n"
     << "set ylabel " << Quote(plot.y_label) << "\n"
     << "set grid\nset key outside right top\n";
  if (plot.log_x) gp << "set logscale x\n";
  if (plot.log_y) gp << "set logscale y\n";
  gp << "plot ";
  // Colours set per series (linetype i + 1, gnuplot's own default order) so
  // that a band takes its series' colour.
  for (size_t k = 0; k < plot.bands.size(); ++k) {
    const PlotBand& b = plot.bands[k];
    gp << Quote(data_path) << " index " << plot.series.size() + k
       << " using 1:2:3 with filledcurves fs transparent solid 0.2 noborder lc " << b.series + 1
       << " title " << Quote(b.title) << ", ";
  }
  for (size_t i = 0; i < plot.series.size(); ++i) {
    if (i) gp << ", ";
    gp << Quote(data_path) << " index " << i << " using 1:2 with "
       << (plot.series[i].points_only ? "points pt 7 ps 0.8" : "linespoints lw 2 pt 7") << " lc "
       << i + 1 << " title " << Quote(plot.series[i].title);
  }
  gp << "\n";
  const std::string warning = RunGnuplot(gp.str(), plot.path, gnuplot);
  std::error_code ec;
  std::filesystem::remove(data_path, ec);
  return warning;
}

std::string RunGnuplot(const std::string& script, const std::string& png, const std::string& gnuplot) {
  if (gnuplot.empty()) return "gnuplot not found: " + png + " not drawn";
  const std::string script_path = png + ".gp";
  {
    std::ofstream gp(script_path);
    gp << script;
    if (!gp) return "cannot write " + script_path + ": " + png + " not drawn";
  }
  // RunChild, not std::system: an interrupt ends gnuplot and the wait
  // (apps/common/child_process.h). A failed drawing leaves no PNG behind, so
  // that no half-drawn figure is taken for one.
  const ChildResult run = RunChild({gnuplot, script_path}, png + ".log", StopRequested());
  std::error_code removed;
  if (run.stopped) {
    std::filesystem::remove(png, removed);
    return "interrupted: " + png + " not drawn";
  }
  if (run.exit_code != 0) {
    std::filesystem::remove(png, removed);
    return "gnuplot failed on " + png + " (see " + png + ".log and " + script_path + ")";
  }
  std::error_code ec;
  std::filesystem::remove(script_path, ec);
  std::filesystem::remove(png + ".log", ec);
  return "";
}

}  // namespace activecal::app
