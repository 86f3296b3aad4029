#include "sweep/report.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sweep/case_runner.hpp"
#include "sweep/number_text.hpp"
#include "sweep/svg_plot.hpp"
#include "sweep/sweep_file.hpp"

namespace hilemu::sweep {

namespace {

using Json = nlohmann::ordered_json;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

struct Result {
  std::size_t index = 0;
  std::string status;
  std::vector<std::pair<std::string, double>> parameters;
  std::string recording;
  std::string varied;
  double percent = nan;
  std::map<std::string, double> metrics;
  std::string verdict;
  std::string difference;
  std::string message;
};

struct MetricColumn {
  std::string name;
  std::string unit;
};

std::string read_whole(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw SweepError(file.string() + ": error: cannot open");
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

Json parse(const std::filesystem::path& file) {
  try {
    return Json::parse(read_whole(file));
  } catch (const Json::parse_error& error) {
    throw SweepError(file.string() + ": error: not JSON (" + error.what() + ")");
  }
}

double number_of(const Json& value) { return value.is_number() ? value.get<double>() : nan; }

std::string string_of(const Json& object, const char* key) {
  const auto found = object.find(key);
  return found != object.end() && found->is_string() ? found->get<std::string>() : std::string{};
}

void write(const std::filesystem::path& file, const std::string& text) {
  std::ofstream stream(file, std::ios::binary | std::ios::trunc);
  stream << text;
  if (!stream.flush()) throw SweepError(file.string() + ": error: cannot write");
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string{"\"\""} : std::string{c};
  return quoted + "\"";
}

std::string short_number(double value) {  // 4 significant digits for the markdown tables
  if (!std::isfinite(value)) return number_text(value);
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value, std::chars_format::general, 4);
  return {text, result.ptr};
}

std::string signed_percent(double value) {
  if (!std::isfinite(value)) return "-";
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value, std::chars_format::fixed, 1);
  std::string out{text, result.ptr};
  if (out == "-0.0") out = "0.0";
  return (value >= 0.0 && out[0] != '-' ? "+" : "") + out + " %";
}

std::string index_list(const std::vector<std::size_t>& indices) {
  std::string text;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    text += (text.empty() ? "" : ",") + std::to_string(indices[i]);
    if (j > i) text += "-" + std::to_string(indices[j]);
    i = j + 1;
  }
  return text;
}

std::string file_safe(const std::string& name) {
  std::string out;
  for (char c : name) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return out;
}

}  // namespace

ReportOutcome write_report(const std::filesystem::path& out) {
  if (!std::filesystem::exists(out / "plan.json")) {
    throw SweepError(out.string() +
                     ": error: no sweep directory (no plan.json): run hilemu sweep case or run into it first");
  }
  const Json plan = parse(out / "plan.json");
  const std::string name = string_of(plan, "name");
  const std::string design = string_of(plan, "design");
  const std::size_t count = plan.at("cases").get<std::size_t>();
  std::vector<std::pair<std::string, double>> base;
  for (const Json& parameter : plan.at("parameters")) {
    base.emplace_back(parameter.at("name").get<std::string>(), number_of(parameter.at("base")));
  }
  const bool regression = design == "regression";
  const bool one_at_a_time = design == "one_at_a_time";

  std::vector<Result> results;
  std::vector<std::size_t> missing, failed, errors;
  std::vector<MetricColumn> columns;
  for (std::size_t index = 0; index < count; ++index) {
    const std::filesystem::path file = result_file(out, index);
    if (!std::filesystem::exists(file)) {
      missing.push_back(index);
      continue;
    }
    const Json json = parse(file);
    Result result;
    result.index = index;
    result.status = string_of(json, "status");
    if (json.contains("parameters")) {
      for (const auto& [key, value] : json.at("parameters").items())
        result.parameters.emplace_back(key, number_of(value));
    }
    result.recording = string_of(json, "recording");
    result.varied = string_of(json, "varied");
    if (json.contains("percent")) result.percent = number_of(json.at("percent"));
    if (json.contains("metrics")) {
      for (const Json& metric : json.at("metrics")) {
        const std::string metric_name = metric.at("name").get<std::string>();
        result.metrics[metric_name] = number_of(metric.at("value"));
        if (std::none_of(columns.begin(), columns.end(),
                         [&](const MetricColumn& c) { return c.name == metric_name; })) {
          columns.push_back({metric_name, string_of(metric, "unit")});
        }
      }
    }
    result.verdict = string_of(json, "verdict");
    result.difference = string_of(json, "difference");
    result.message = string_of(json, "message");
    if (result.status == "failed") failed.push_back(index);
    if (result.status != "ok" && result.status != "failed") errors.push_back(index);
    results.push_back(std::move(result));
  }

  // report.csv
  std::string csv = "index,status";
  if (regression) csv += ",recording";
  for (const auto& [parameter, value] : base) csv += "," + csv_field(parameter);
  if (one_at_a_time) csv += ",varied,percent";
  for (const MetricColumn& column : columns) csv += "," + csv_field(column.name + " [" + column.unit + "]");
  csv += "\n";
  for (const Result& result : results) {
    csv += std::to_string(result.index) + "," + result.status;
    if (regression) csv += "," + csv_field(result.recording);
    for (std::size_t p = 0; p < base.size(); ++p) {
      csv += "," + (p < result.parameters.size() ? number_text(result.parameters[p].second) : std::string{});
    }
    if (one_at_a_time)
      csv += "," + csv_field(result.varied) + "," + (std::isnan(result.percent) ? "" : number_text(result.percent));
    for (const MetricColumn& column : columns) {
      const auto found = result.metrics.find(column.name);
      csv += "," + (found == result.metrics.end() ? std::string{} : number_text(found->second));
    }
    csv += "\n";
  }
  write(out / "report.csv", csv);

  // report.json
  std::string json = "{\n  \"name\": " + json_string(name) + ",\n  \"design\": " + json_string(design) +
                     ",\n  \"cases\": " + std::to_string(count) + ",\n  \"parameters\": [";
  for (std::size_t p = 0; p < base.size(); ++p) {
    json += std::string{p ? ", " : ""} + "{\"name\": " + json_string(base[p].first) +
            ", \"base\": " + json_number(base[p].second) + "}";
  }
  json += "],\n  \"metrics\": [";
  for (std::size_t m = 0; m < columns.size(); ++m) {
    json += std::string{m ? ", " : ""} + "{\"name\": " + json_string(columns[m].name) +
            ", \"unit\": " + json_string(columns[m].unit) + "}";
  }
  json += "],\n  \"results\": [\n";
  for (std::size_t r = 0; r < results.size(); ++r) {
    const Result& result = results[r];
    json += "    {\"index\": " + std::to_string(result.index) + ", \"status\": " + json_string(result.status);
    if (regression) json += ", \"recording\": " + json_string(result.recording);
    json += ", \"parameters\": {";
    for (std::size_t p = 0; p < result.parameters.size(); ++p) {
      json += std::string{p ? ", " : ""} + json_string(result.parameters[p].first) + ": " +
              json_number(result.parameters[p].second);
    }
    json += "}";
    if (one_at_a_time) {
      json += ", \"varied\": " + (result.varied.empty() ? std::string{"null"} : json_string(result.varied)) +
              ", \"percent\": " + json_number(result.percent);
    }
    json += ", \"metrics\": {";
    bool first = true;
    for (const MetricColumn& column : columns) {
      const auto found = result.metrics.find(column.name);
      if (found == result.metrics.end()) continue;
      json += std::string{first ? "" : ", "} + json_string(column.name) + ": " + json_number(found->second);
      first = false;
    }
    json += "}, \"verdict\": " + json_string(result.verdict) + ", \"difference\": " + json_string(result.difference) +
            ", \"message\": " + json_string(result.message) + "}" + (r + 1 < results.size() ? "," : "") + "\n";
  }
  const auto json_list = [](const std::vector<std::size_t>& list) {
    std::string text = "[";
    for (std::size_t i = 0; i < list.size(); ++i) text += (i ? ", " : "") + std::to_string(list[i]);
    return text + "]";
  };
  json += "  ],\n  \"missing\": " + json_list(missing) + ",\n  \"failed\": " + json_list(failed) +
          ",\n  \"errors\": " + json_list(errors) + "\n}\n";
  write(out / "report.json", json);

  // plots/
  std::vector<std::string> plots;
  std::filesystem::create_directories(out / "plots");
  const Result* base_result = nullptr;
  for (const Result& result : results) {
    if (one_at_a_time && result.varied.empty() && result.status != "error") base_result = &result;
  }
  if (!regression) {
    for (const MetricColumn& column : columns) {
      for (std::size_t p = 0; p < base.size(); ++p) {
        std::vector<Point> points;
        for (const Result& result : results) {
          if (one_at_a_time && !result.varied.empty() && result.varied != base[p].first) continue;
          const auto found = result.metrics.find(column.name);
          if (found == result.metrics.end() || p >= result.parameters.size()) continue;
          points.push_back({result.parameters[p].second, found->second});
        }
        const std::string file = file_safe(column.name) + "__vs__" + file_safe(base[p].first) + ".svg";
        write(out / "plots" / file, scatter_svg(column.name + " against " + base[p].first, base[p].first,
                                                column.name + " [" + column.unit + "]", points));
        plots.push_back(file);
      }
      if (one_at_a_time && base_result != nullptr && base_result->metrics.count(column.name)) {
        const double reference = base_result->metrics.at(column.name);
        std::vector<TornadoBar> bars;
        for (const auto& [parameter, value] : base) {
          TornadoBar bar;
          bar.label = parameter;
          for (const Result& result : results) {
            if (result.varied != parameter || std::isnan(result.percent) || !result.metrics.count(column.name))
              continue;
            bar.levels.push_back(result.percent);
            bar.changes.push_back((result.metrics.at(column.name) - reference) / std::abs(reference) * 100.0);
          }
          if (!bar.levels.empty()) bars.push_back(std::move(bar));
        }
        if (!bars.empty()) {
          const std::string file = "tornado__" + file_safe(column.name) + ".svg";
          write(out / "plots" / file, tornado_svg(column.name + ": change from the base case", bars));
          plots.push_back(file);
        }
      }
    }
  }

  // summary.md
  std::string md = "# Sweep " + name + "\n\n";
  md += "Design: " + design + ", " + std::to_string(count) +
        " cases: " + std::to_string(results.size() - failed.size() - errors.size()) + " ok, " +
        std::to_string(failed.size()) + " failed, " + std::to_string(errors.size()) + " could not run, " +
        std::to_string(missing.size()) + " missing.\n\n";
  if (!failed.empty()) md += "Failed: `--indices " + index_list(failed) + "`\n\n";
  if (!errors.empty()) md += "Could not run: `--indices " + index_list(errors) + "`\n\n";
  if (!missing.empty()) md += "Missing: `--indices " + index_list(missing) + "`\n\n";
  if (one_at_a_time && base_result != nullptr) {
    md +=
        "## Sensitivity, one parameter at a time\n\nEach metric of each case, and its change from the base case "
        "(case " +
        std::to_string(base_result->index) + ").\n\n| parameter | change |";
    for (const MetricColumn& column : columns) md += " " + column.name + " [" + column.unit + "] |";
    md += "\n|---|---|";
    for (std::size_t m = 0; m < columns.size(); ++m) md += "---|";
    md += "\n| (base) | 0 % |";
    for (const MetricColumn& column : columns) {
      const auto found = base_result->metrics.find(column.name);
      md += " " + (found == base_result->metrics.end() ? std::string{"-"} : short_number(found->second)) + " |";
    }
    md += "\n";
    for (const Result& result : results) {
      if (result.varied.empty()) continue;
      md += "| " + result.varied + " | " +
            (std::isnan(result.percent) ? std::string{"-"} : signed_percent(result.percent)) + " |";
      for (const MetricColumn& column : columns) {
        const auto found = result.metrics.find(column.name);
        const auto reference = base_result->metrics.find(column.name);
        if (found == result.metrics.end()) {
          md += " - |";
          continue;
        }
        md += " " + short_number(found->second);
        if (reference != base_result->metrics.end()) {
          md += " (" + signed_percent((found->second - reference->second) / std::abs(reference->second) * 100.0) + ")";
        }
        md += " |";
      }
      md += "\n";
    }
    md += "\n";
  }
  md += "## Cases\n\n| index | status |";
  if (regression) md += " recording |";
  for (const auto& [parameter, value] : base) md += " " + parameter + " |";
  for (const MetricColumn& column : columns) md += " " + column.name + " |";
  md += "\n|---|---|";
  for (std::size_t i = 0; i < base.size() + columns.size() + (regression ? 1 : 0); ++i) md += "---|";
  md += "\n";
  for (const Result& result : results) {
    md += "| " + std::to_string(result.index) + " | " + result.status + " |";
    if (regression) md += " " + result.recording + " |";
    for (std::size_t p = 0; p < base.size(); ++p) {
      md += " " + (p < result.parameters.size() ? short_number(result.parameters[p].second) : std::string{}) + " |";
    }
    for (const MetricColumn& column : columns) {
      const auto found = result.metrics.find(column.name);
      md += " " + (found == result.metrics.end() ? std::string{"-"} : short_number(found->second)) + " |";
    }
    md += "\n";
  }
  bool any_detail = false;
  for (const Result& result : results) {
    if (result.status == "ok") continue;
    if (!any_detail) md += "\n## Failures\n";
    any_detail = true;
    md += "\n### Case " + std::to_string(result.index) + (result.recording.empty() ? "" : ": " + result.recording) +
          " (" + result.status + ")\n\n";
    if (!result.verdict.empty()) md += result.verdict + "\n\n";
    if (!result.message.empty()) md += "```\n" + result.message + "\n```\n";
    if (!result.difference.empty())
      md += "```\n" + result.difference + (result.difference.back() == '\n' ? "" : "\n") + "```\n";
  }
  if (!plots.empty()) {
    md += "\n## Plots\n\n";
    for (const std::string& plot : plots) {
      if (plot.rfind("tornado__", 0) == 0) md += "![" + plot + "](plots/" + plot + ")\n\n";
    }
    md += "Each metric against each parameter:";
    for (const std::string& plot : plots) {
      if (plot.rfind("tornado__", 0) != 0) md += " [" + plot.substr(0, plot.size() - 4) + "](plots/" + plot + ")";
    }
    md += "\n";
  }
  write(out / "summary.md", md);

  ReportOutcome outcome;
  outcome.text = "hilemu sweep report: " + name + ": " + std::to_string(count) + " cases, " +
                 std::to_string(results.size() - failed.size() - errors.size()) + " ok, " +
                 std::to_string(failed.size()) + " failed, " + std::to_string(errors.size()) + " could not run, " +
                 std::to_string(missing.size()) + " missing; wrote report.csv, report.json, summary.md" +
                 (plots.empty() ? std::string{} : ", " + std::to_string(plots.size()) + " plots") + " in " +
                 out.string() + "\n";
  if (!failed.empty()) outcome.text += "  failed: --indices " + index_list(failed) + "\n";
  if (!errors.empty()) outcome.text += "  could not run: --indices " + index_list(errors) + "\n";
  if (!missing.empty()) outcome.text += "  missing: --indices " + index_list(missing) + "\n";
  for (const Result& result : results) {
    if (result.status == "ok") continue;
    outcome.text += "  case " + std::to_string(result.index) +
                    (result.recording.empty() ? "" : " " + result.recording) + ": " +
                    (result.message.empty() ? result.verdict : result.message) + "\n";
    if (!result.difference.empty()) outcome.text += result.difference;
  }
  outcome.exit_status = failed.empty() && errors.empty() && missing.empty() ? 0 : 1;
  return outcome;
}

}  // namespace hilemu::sweep
