#include "estimation/report/plot.h"

#include <fcntl.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "estimation/report/child_process.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/io/input_guard.h"

namespace activecal::report {

namespace fs = std::filesystem;

std::string GnuplotQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string GnuplotNumber(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

Status CheckPng(const std::string& bytes, int* width, int* height) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || bytes.compare(0, 8, reinterpret_cast<const char*>(kSignature), 8) != 0)
    return Status::Error("not a PNG file (no PNG signature)");
  const auto u32 = [&](size_t at) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  size_t at = 8;
  bool first = true;
  while (at + 12 <= bytes.size()) {
    const uint64_t length = u32(at);
    const std::string type = bytes.substr(at + 4, 4);
    if (at + 12 + length > bytes.size()) return Status::Error("truncated PNG (chunk " + type + " runs past the end)");
    if (first) {
      if (type != "IHDR" || length != 13) return Status::Error("PNG without an IHDR chunk first");
      if (width) *width = static_cast<int>(u32(at + 8));
      if (height) *height = static_cast<int>(u32(at + 12));
      first = false;
    }
    at += 12 + length;
    if (type == "IEND") {
      if (at != bytes.size()) return Status::Error("PNG with bytes after IEND");
      return Status::Ok();
    }
  }
  return Status::Error("truncated PNG (no IEND chunk)");
}

std::string FindGnuplot() {
  if (const char* env = std::getenv("ACTIVECAL_GNUPLOT")) {
    return fs::exists(env) ? std::string(env) : std::string();
  }
  return FindExecutable("gnuplot").empty() ? "" : "gnuplot";
}

namespace {

// Our own scratch files read back through the input guard, as every file
// a program reads (a file gnuplot did not write reads as empty).
std::string ReadBytes(const std::string& path, InputKind kind) {
  auto bytes = ReadInputFile(path, kind);
  return bytes.ok() ? *bytes : std::string();
}

// gnuplot on `script`, without a shell (a path may hold any character) and
// interruptible: RunChild polls the caller's stop predicate and ends gnuplot
// when asked (child_process.h); stderr into `log`. True when it ran and
// exited 0.
bool RunGnuplotScript(const std::string& gnuplot, const std::string& script, const std::string& log,
                      const std::function<bool()>& should_stop) {
  const ChildResult run = RunChild({gnuplot, script}, log, should_stop);
  return run.started && !run.stopped && run.exit_code == 0;
}

// The first line of gnuplot's complaint, for a one-line warning.
std::string FirstError(const std::string& log) {
  std::istringstream in(ReadBytes(log, InputKind::kScratch));
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t^") == std::string::npos) continue;
    last = line;
    if (line.find("error") != std::string::npos || line.find("warning") != std::string::npos) break;
  }
  return last.empty() ? "no message" : last.substr(0, 200);
}

std::string FigureScript(const FigureSpec& f, const std::string& png) {
  std::ostringstream gp;
  gp << "reset session\n"
     << "set terminal pngcairo size " << f.width << "," << f.height << " noenhanced font 'Sans,11'\n"
     << "set output " << GnuplotQuote(png) << "\n"
     << "set title " << GnuplotQuote(f.title) << "\n"
     << "set xlabel " << GnuplotQuote(f.x_label) << "\n"
     << "set ylabel " << GnuplotQuote(f.y_label) << "\n";
  if (!f.z_label.empty()) gp << "set zlabel " << GnuplotQuote(f.z_label) << " rotate parallel\n";
  gp << f.commands << "\nunset output\n";
  return gp.str();
}

}  // namespace

std::vector<std::string> DrawFigures(const std::vector<FigureSpec>& figures, const std::string& dir,
                                     const std::string& gnuplot, const std::function<bool()>& should_stop) {
  std::vector<std::string> warnings(figures.size());
  if (figures.empty()) return warnings;
  if (gnuplot.empty()) {
    for (size_t i = 0; i < figures.size(); ++i) warnings[i] = "gnuplot not found: " + figures[i].file + " not drawn";
    return warnings;
  }
  std::string templ = (fs::temp_directory_path() / "activecal_figures_XXXXXX").string();
  if (::mkdtemp(templ.data()) == nullptr) {
    for (size_t i = 0; i < figures.size(); ++i)
      warnings[i] = "no scratch folder under " + fs::temp_directory_path().string() + ": " + figures[i].file +
                    " not drawn";
    return warnings;
  }
  const fs::path scratch(templ);
  const auto png = [&](size_t i) { return (scratch / ("figure_" + std::to_string(i) + ".png")).string(); };
  // A figure is done when its scratch file is a whole PNG of the size asked
  // for; then it is written into place.
  std::vector<bool> done(figures.size(), false);
  const auto collect = [&](size_t i) {
    if (done[i]) return true;
    const std::string bytes = ReadBytes(png(i), InputKind::kImage);
    int w = 0, h = 0;
    const Status ok = CheckPng(bytes, &w, &h);
    if (!ok.ok()) {
      warnings[i] = "gnuplot wrote no usable " + figures[i].file + " (" + ok.message() + ")";
      return false;
    }
    if (w != figures[i].width || h != figures[i].height) {
      warnings[i] = "gnuplot drew " + figures[i].file + " at " + std::to_string(w) + "x" + std::to_string(h) +
                    " instead of " + std::to_string(figures[i].width) + "x" + std::to_string(figures[i].height);
      return false;
    }
    const Status written = WriteFileAtomically((fs::path(dir) / figures[i].file).string(), bytes);
    warnings[i] = written.ok() ? "" : written.message();
    done[i] = written.ok();
    return true;
  };
  {
    std::ofstream all(scratch / "all.gp");
    for (size_t i = 0; i < figures.size(); ++i) all << FigureScript(figures[i], png(i));
  }
  const bool all_ok = RunGnuplotScript(gnuplot, (scratch / "all.gp").string(), (scratch / "all.log").string(), should_stop);
  for (size_t i = 0; i < figures.size(); ++i) {
    if (all_ok && collect(i)) continue;
    // One figure's error stops gnuplot: draw the rest one by one, each
    // failure with its own message.
    const std::string one = (scratch / ("figure_" + std::to_string(i) + ".gp")).string();
    const std::string log = one + ".log";
    {
      std::ofstream gp(one);
      gp << FigureScript(figures[i], png(i));
    }
    if (!RunGnuplotScript(gnuplot, one, log, should_stop)) {
      warnings[i] = "gnuplot failed on " + figures[i].file + ": " + FirstError(log);
      continue;
    }
    collect(i);
  }
  std::error_code ec;
  fs::remove_all(scratch, ec);
  return warnings;
}

std::string WritePlot(const Plot& plot, const std::string& gnuplot, const std::function<bool()>& should_stop) {
  for (const PlotBand& b : plot.bands) {
    if (b.series >= plot.series.size()) return "plot " + plot.path + ": a band names a missing series";
  }
  if (gnuplot.empty()) return "gnuplot not found: " + plot.path + " not drawn (the CSVs hold the data)";
  FigureSpec f;
  const fs::path path(plot.path);
  f.file = path.filename().string();
  f.title = plot.title;
  f.x_label = plot.x_label;
  f.y_label = plot.y_label;
  std::ostringstream gp;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& s = plot.series[i];
    gp << "$s" << i << " << EOD\n";
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k)
      gp << GnuplotNumber(s.x[k]) << ' ' << GnuplotNumber(s.y[k]) << '\n';
    gp << "EOD\n";
  }
  for (size_t k = 0; k < plot.bands.size(); ++k) {
    const PlotBand& b = plot.bands[k];
    const PlotSeries& s = plot.series[b.series];
    gp << "$b" << k << " << EOD\n";
    for (size_t i = 0; i < s.x.size() && i < b.low.size() && i < b.high.size(); ++i)
      gp << GnuplotNumber(s.x[i]) << ' ' << GnuplotNumber(b.low[i]) << ' ' << GnuplotNumber(b.high[i]) << '\n';
    gp << "EOD\n";
  }
  gp << "set grid\nset key outside right top\n";
  if (plot.log_x) gp << "set logscale x\n";
  if (plot.log_y) gp << "set logscale y\n";
  gp << "plot ";
  // Colours set per series (linetype i + 1, gnuplot's own default order) so
  // that a band takes its series' colour.
  for (size_t k = 0; k < plot.bands.size(); ++k) {
    const PlotBand& b = plot.bands[k];
    gp << "$b" << k << " using 1:2:3 with filledcurves fs transparent solid 0.2 noborder lc " << b.series + 1
       << " title " << GnuplotQuote(b.title) << ", ";
    f.legend.push_back(b.title);
  }
  for (size_t i = 0; i < plot.series.size(); ++i) {
    if (i) gp << ", ";
    gp << "$s" << i << " using 1:2 with "
       << (plot.series[i].points_only ? "points pt 7 ps 0.8" : "linespoints lw 2 pt 7") << " lc " << i + 1
       << " title " << GnuplotQuote(plot.series[i].title);
    f.legend.push_back(plot.series[i].title);
  }
  gp << "\n";
  f.commands = gp.str();
  const std::string dir = path.has_parent_path() ? path.parent_path().string() : ".";
  return DrawFigures({f}, dir, gnuplot, should_stop).front();
}

}  // namespace activecal::report
