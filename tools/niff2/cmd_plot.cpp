// `niff2 plot FILE --group N --channel NAME [--from F] [--to F] --out curve.svg
//  [--width W] [--height H]`: an SVG of every component of one keyed channel of AnimGroup N over
// time (niff2::plot::plot_channel: sampled with the reference rules, keys marked, HERMITE tangents
// drawn at the keys, axes with tick labels, a legend).
//
// Exit: 2 when FILE cannot be read, N is not an AnimGroup of the file, NAME is not a channel
// name, the group has no keys on that channel, the range is empty or the SVG cannot be written;
// 1 when the channel's keys do not strictly increase (SEMANTICS §1: the channel is absent) or a
// key's value or differential is not finite (it has no curve to draw);
// 0 otherwise.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "load.hpp"
#include "options.hpp"
#include "plot.hpp"

namespace {

struct PlotCliOptions {
  std::string file;
  std::size_t group = 0;
  std::string channel;
  std::optional<double> from, to;
  std::string out;
  double width = 960, height = 540;
};

std::string channel_names() {
  std::string s;
  for (int c = 0; c < niff2::kChannelCount; ++c) {
    if (c) s += ", ";
    s += niff2::channel_name(static_cast<niff2::Channel>(c));
  }
  return s;
}

// The channel named `name`, in any letter case ("translation", "ROTATEX").
std::optional<niff2::Channel> channel_named(const std::string& name) {
  auto lower = [](std::string_view s) {
    std::string out(s);
    for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return out;
  };
  for (int c = 0; c < niff2::kChannelCount; ++c) {
    const auto channel = static_cast<niff2::Channel>(c);
    if (lower(niff2::channel_name(channel)) == lower(name)) return channel;
  }
  return std::nullopt;
}

// The first key of the channel whose value or differential is not finite: such a key has no
// curve to draw (the plot would show it at 0).
template <std::size_t N>
std::optional<std::size_t> first_non_finite(const std::vector<niff2::Key<N>>& keys) {
  auto finite = [](niff2::Float32 f) { return std::isfinite(static_cast<float>(f)); };
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (!std::all_of(keys[i].value.begin(), keys[i].value.end(), finite) ||
        !std::all_of(keys[i].differential.begin(), keys[i].differential.end(), finite))
      return i;
  return std::nullopt;
}

std::optional<std::size_t> first_non_finite(const niff2::ChannelBlock& b, niff2::Channel channel) {
  using niff2::Channel;
  switch (channel) {
    case Channel::kRotateAxis:
      return first_non_finite(b.rotate_axis);
    case Channel::kRotateX:
      return first_non_finite(b.rotate_x);
    case Channel::kRotateY:
      return first_non_finite(b.rotate_y);
    case Channel::kRotateZ:
      return first_non_finite(b.rotate_z);
    case Channel::kOrientationXY:
      return first_non_finite(b.orientation_xy);
    case Channel::kTranslation:
      return first_non_finite(b.translation);
    case Channel::kUniqueScale:
      return first_non_finite(b.unique_scale);
    case Channel::kClassicalScale:
      return first_non_finite(b.classical_scale);
  }
  return std::nullopt;
}

void run_plot(const PlotCliOptions& o, int& exit_code) {
  const auto channel = channel_named(o.channel);
#include "options.hpp"
  if (!channel) {
    std::cerr << "error usage: unknown channel \"" << o.channel << "\" (one of " << channel_names()
              << ")\n";
    exit_code = 2;
    return;
  }
  auto loaded = niff2::cli::load(o.file);
  if (!loaded) {
    exit_code = 2;
    return;
  }
  const niff2::File& file = loaded->file;
  const niff2::AnimList* anims = file.anims();
  const std::size_t groups = niff2::count(anims);
  if (o.group >= groups) {
    std::cerr << "error usage: AnimGroup " << o.group << " does not exist (" << o.file << " has "
              << groups << ")\n";
    exit_code = 2;
    return;
  }
  const niff2::AnimGroup& g = anims->elements[o.group];
  std::string name;
  if (const auto* names = file.names(); names && g.name_index < names->elements.size())
    name = names->elements[g.name_index].str();

  if (g.channels) {
    if (const auto bad = first_non_finite(*g.channels, *channel)) {
      std::cerr << "error non-finite-value " << o.file << ":0x0 AnimList/AnimGroup[" << o.group
                << "]/" << niff2::channel_name(*channel) << '[' << *bad
                << "]: a value or differential is not finite; nothing plotted\n";
      exit_code = 1;
      return;
    }
  }

  niff2::plot::PlotOptions po;
  po.from = o.from;
  po.to = o.to;
  po.width = o.width;
  po.height = o.height;
  po.title = std::filesystem::path(o.file).filename().string() + ": AnimGroup[" +
             std::to_string(o.group) + "]" + (name.empty() ? "" : " \"" + name + "\"") + " " +
             std::string(niff2::channel_name(*channel));
  const niff2::plot::Plot plot = niff2::plot::plot_channel(g, *channel, po);
  if (plot.svg.empty()) {
    const bool invalid = plot.error.find("do not strictly increase") != std::string::npos;
    std::cerr << "error " << (invalid ? "keys-not-increasing" : "usage") << ' ' << o.file
              << ":0x0 AnimList/AnimGroup[" << o.group << "]/" << niff2::channel_name(*channel)
              << ": " << plot.error << '\n';
    exit_code = invalid ? 1 : 2;
    return;
  }
  const std::vector<std::uint8_t> bytes(plot.svg.begin(), plot.svg.end());
  if (!niff2::cli::write_bytes(o.out, bytes)) {
    std::cerr << "error unwritable " << o.out << ":0x0 : cannot write the file\n";
    exit_code = 2;
    return;
  }
  std::cout << "wrote " << o.out << ": AnimGroup[" << o.group << "] "
            << niff2::channel_name(*channel) << ", " << plot.components << " component(s), frames "
            << plot.from << ".." << plot.to << ", " << plot.keys << " key(s), " << plot.tangents
            << " tangent segment(s), " << plot.samples << " samples per curve\n";
  exit_code = 0;
}

}  // namespace

void register_plot_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("plot", "Plot one channel of an AnimGroup over time as SVG");
  auto o = std::make_shared<PlotCliOptions>();
  cmd->add_option("FILE", o->file, "NIFF file")->required();
  niff2::cli::add_count_option(*cmd, "--group", o->group, "AnimGroup index")->required();
  cmd->add_option("--channel", o->channel, "channel name: " + channel_names())->required();
  niff2::cli::add_real_option(*cmd, "--from", o->from,
                              "first frame (default: the channel's first key)");
  niff2::cli::add_real_option(*cmd, "--to", o->to, "last frame (default: the channel's last key)");
  cmd->add_option("--out", o->out, "SVG file to write")->required();
  niff2::cli::add_real_option(*cmd, "--width", o->width, "picture width in pixels", {320, 10000})
      ->capture_default_str();
  niff2::cli::add_real_option(*cmd, "--height", o->height, "picture height in pixels", {200, 10000})
      ->capture_default_str();
  cmd->callback([o, &exit_code] { run_plot(*o, exit_code); });
}
