#include "figures_command.h"

#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <fstream>
#include <iostream>

namespace dextwin::cli {
namespace {

int fail(int code, const std::string& message) {
  std::cerr << "dextwin figures: " << message << "\n";
  return code;
}

void writePretty(const boost::json::value& v, int indent, std::string& out) {
  const std::string inner(static_cast<std::size_t>(indent + 2), ' ');
  if (v.is_object() && !v.as_object().empty()) {
    out += "{\n";
    bool first = true;
    for (const auto& member : v.as_object()) {
      if (!first) out += ",\n";
      first = false;
      out += inner + boost::json::serialize(boost::json::value(member.key())) + ": ";
      writePretty(member.value(), indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (v.is_array() && !v.as_array().empty()) {
    out += "[\n";
    bool first = true;
    for (const auto& element : v.as_array()) {
      if (!first) out += ",\n";
      first = false;
      out += inner;
      writePretty(element, indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else {
    out += boost::json::serialize(v);
  }
}

}  // namespace

std::string prettyJson(const boost::json::value& value) {
  std::string out;
  writePretty(value, 0, out);
  return out + "\n";
}

void addFiguresCommand(CLI::App& app, FiguresArgs& args, int& exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "figures", "Print a live session's figures (the keys of simulate's report) as JSON");
  addServerOptions(*cmd, args.server, "Seconds to wait for the server at most");
  cmd->add_option("--session", args.session_id, "Session id")->required();
  cmd->add_option("--out", args.out_path, "File to write the JSON into (default: stdout)");
  cmd->callback([&args, &exit_code] { exit_code = runFigures(args); });
}

int runFigures(const FiguresArgs& args) {
  auto url = sessionServerUrl(args.server, args.session_id);
  if (!url) return fail(kExitRefused, url.error().message);
  const std::string target = "/api/v1/sessions/" + args.session_id + "/figures";
  auto reply = httpRequest(*url, "GET", target, "", timeoutOf(args.server));
  if (!reply.ok()) return fail(exitCodeOf(reply.error), reply.error.message);
  if (reply.value->status != 200) {
    return fail(kExitFailed, describeErrorReply("GET " + target, *reply.value));
  }
  boost::system::error_code ec;
  const boost::json::value figures = boost::json::parse(reply.value->body, ec);
  if (ec) return fail(kExitFailed, "GET " + target + ": a reply that is not JSON: " + ec.message());
  const std::string text = prettyJson(figures);
  if (args.out_path.empty() || args.out_path == "-") {
    std::cout << text << std::flush;
    return std::cout ? kExitOk : kExitFailed;
  }
  std::ofstream out(args.out_path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return fail(kExitFailed, "--out " + args.out_path + ": cannot write the figures");
  return kExitOk;
}

}  // namespace dextwin::cli
