// `irsim devices list|show ID` and `irsim devicebench ...`: the device catalog
// (content/devices/*.json) and the virtual bench (sim/devicebench.h).
#include <cmath>
#include <cstdio>
#include <string>

#include "cli/command.h"
#include "content/content.h"
#include "sim/device.h"
#include "sim/devicebench.h"
#include "sim/script.h"

namespace app {
namespace {

int DevicesRun(Args& args, Io& io) {
  const std::string sub = args.Positional("subcommand (list or show)");
  std::string id;
  if (sub == "show") id = args.Positional("device id");
  if (!args.Finish()) return args.Usage();
  if (sub != "list" && sub != "show") {
    args.Fail("unknown subcommand " + sim::QuoteToken(sub) + " (list or show)");
    return args.Usage();
  }
  auto cat = sim::LoadDeviceCatalog(DevicesDir());
  if (!cat.ok()) {
    Print(io.err, "irsim devices: %s\n", cat.error().message.c_str());
    return 1;
  }
  if (sub == "list") {
    for (const auto& d : cat->devices)
      Print(io.out, "%-28s %-15s %8.3f %8.0f\n", d.id.c_str(), sim::DeviceKindName(d.kind), d.outer_diameter_mm,
                  d.length_mm);
    return 0;
  }
  const sim::DeviceDesc* d = cat->Find(id);
  if (!d) {
    Print(io.err, "irsim devices: unknown device %s (see 'irsim devices list')\n", sim::QuoteToken(id).c_str());
    return 1;
  }
  Print(io.out, "# %s (%s)\n", d->id.c_str(), d->file.c_str());
  Print(io.out, "%s\n", d->definition_json.c_str());
  // derived figures, for checking the entry
  Print(io.out, "# derived: EI at tip %.3g N*mm^2, at 100 mm %.3g, at body %.3g; EA %.4g N; mass %.3g g/m\n",
              sim::DeviceEI(*d, 0) * 1e6, sim::DeviceEI(*d, 0.1) * 1e6, sim::DeviceEI(*d, d->length_mm * sim::kMm) * 1e6,
              sim::DeviceEA(*d, 0), sim::DeviceMassPerLength(*d) * 1e3);
  const sim::Real body = d->length_mm * sim::kMm;
  Print(io.out, "# derived: GJ at tip %.3g N*mm^2, at body %.3g", sim::DeviceGJ(*d, 0) * 1e6, sim::DeviceGJ(*d, body) * 1e6);
  for (const auto& b : d->braids)
    Print(io.out, "; braid %.0f-%.0f mm adds %.3g N*mm^2", b.from_mm, b.to_mm, b.gj_N_mm2);
  Print(io.out, "\n");
  return 0;
}

void PrintJsonNumber(std::ostream& out, const char* key, double v, bool last = false) {
  Print(out, "  \"%s\": %.6g%s\n", key, std::isfinite(v) ? v : 0.0, last ? "" : ",");
}

int BenchRun(Args& args, Io& io) {
  const std::string id = args.Option("--device");
  const std::string test = args.Option("--test", "cantilever");
  sim::BenchDesc b;
  // a bench's ranges: a device is at most a few metres long; a load past a meganewton is a slip
  // of the keyboard (1e308 was handed to the solver), while one that merely does not converge
  // (a kilonewton on a wire) is the solver's to report
  b.length_mm = args.Number("--length", 50, 0, 5000);
  b.span_mm = args.Number("--span", 0, 0, 5000);
  b.load_N = args.Number("--load", 0.01, 0, 1e6);
  b.offset_mm = args.Number("--offset", 0, 0, 5000);
  b.gravity = args.Flag("--gravity");
  const bool json = args.Flag("--json");
  if (!args.Finish()) return args.Usage();
  if (id.empty()) {
    args.Fail("--device ID is required");
    return args.Usage();
  }
  if (!sim::ParseBenchTest(test, b.test)) {
    args.Fail("unknown --test " + sim::QuoteToken(test) + " (cantilever, three-point, buckling)");
    return args.Usage();
  }
  if (!(b.length_mm > 0) || (b.test == sim::BenchTest::ThreePoint && b.span_mm < 0)) {
    args.Fail("--length / --span must be > 0");
    return args.Usage();
  }
  if (b.load_N < 0 || b.offset_mm < 0) {
    args.Fail("--load and --offset must be >= 0");
    return args.Usage();
  }
  auto cat = sim::LoadDeviceCatalog(DevicesDir());
  if (!cat.ok()) {
    Print(io.err, "irsim devicebench: %s\n", cat.error().message.c_str());
    return 1;
  }
  const sim::DeviceDesc* d = cat->Find(id);
  if (!d) {
    Print(io.err, "irsim devicebench: unknown device %s (see 'irsim devices list')\n", sim::QuoteToken(id).c_str());
    return 1;
  }
  auto r = sim::RunDeviceBench(*d, b);
  if (!r.ok()) {
    Print(io.err, "irsim devicebench: %s\n", r.error().message.c_str());
    return 1;
  }
  const sim::BenchResult& o = r.value();
  if (!json) {
    Print(io.out, "%s %s: length %.1f mm, offset %.1f mm, load %.4g N, EI %.4g N*mm^2 (%.4g..%.4g), %d nodes\n",
                o.device.c_str(), sim::BenchTestName(o.test), o.length_mm, o.offset_mm, o.load_N, o.ei_N_mm2,
                o.ei_min_N_mm2, o.ei_max_N_mm2, o.nodes);
    if (o.test == sim::BenchTest::Cantilever)
      Print(io.out, "tip deflection %.4f mm, slope %.3f deg, implied EI %.4g N*mm^2\n", o.tip_deflection_mm,
                  o.tip_slope_deg, o.ei_implied_N_mm2);
    else if (o.test == sim::BenchTest::ThreePoint)
      Print(io.out, "midspan deflection %.4f mm, implied EI %.4g N*mm^2\n", o.midspan_deflection_mm, o.ei_implied_N_mm2);
    else
      Print(io.out, "critical load %.5g N (Euler pi^2 EI / 4L^2 = %.5g N)\n", o.critical_load_N, o.euler_load_N);
    return 0;
  }
  Print(io.out, "{\n  \"device\": \"%s\",\n  \"test\": \"%s\",\n", o.device.c_str(), sim::BenchTestName(o.test));
  PrintJsonNumber(io.out, "length_mm", o.length_mm);
  if (o.test == sim::BenchTest::ThreePoint) PrintJsonNumber(io.out, "span_mm", o.span_mm);
  PrintJsonNumber(io.out, "offset_mm", o.offset_mm);
  PrintJsonNumber(io.out, "load_N", o.load_N);
  Print(io.out, "  \"gravity\": %s,\n", b.gravity ? "true" : "false");
  PrintJsonNumber(io.out, "ei_N_mm2", o.ei_N_mm2);
  if (!o.uniform) {
    PrintJsonNumber(io.out, "ei_min_N_mm2", o.ei_min_N_mm2);
    PrintJsonNumber(io.out, "ei_max_N_mm2", o.ei_max_N_mm2);
  }
  if (o.test == sim::BenchTest::Cantilever) {
    PrintJsonNumber(io.out, "tip_deflection_mm", o.tip_deflection_mm);
    PrintJsonNumber(io.out, "tip_horizontal_mm", o.tip_horizontal_mm);
    PrintJsonNumber(io.out, "tip_slope_deg", o.tip_slope_deg);
    PrintJsonNumber(io.out, "ei_implied_N_mm2", o.ei_implied_N_mm2);
  } else if (o.test == sim::BenchTest::ThreePoint) {
    PrintJsonNumber(io.out, "midspan_deflection_mm", o.midspan_deflection_mm);
    PrintJsonNumber(io.out, "ei_implied_N_mm2", o.ei_implied_N_mm2);
  } else {
    PrintJsonNumber(io.out, "critical_load_N", o.critical_load_N);
    PrintJsonNumber(io.out, "euler_load_N", o.euler_load_N);
  }
  PrintJsonNumber(io.out, "iterations", o.iterations);
  PrintJsonNumber(io.out, "residual_N", o.residual_N);
  PrintJsonNumber(io.out, "nodes", o.nodes, true);
  Print(io.out, "}\n");
  return 0;
}

}  // namespace

extern const Command kDevicesCommand = {"devices", "list the device catalog or show one device",
              "usage: irsim devices list\n"
              "       irsim devices show ID\n\n"
              "list: one device per line: id, kind, outer diameter (mm), length (mm).\n"
              "show: the full definition of device ID as authored, plus derived EI / EA / mass.\n"
              "The catalog is read from CONTENT/devices/*.json (see --content).\n"
              "Exit 1 if the catalog has an error or the id is unknown.\n",
              DevicesRun};

extern const Command kDevicebenchCommand = {"devicebench", "virtual bench test of a catalog device on the trainer's rod model",
              "usage: irsim devicebench --device ID [--test cantilever|three-point|buckling]\n"
              "                         [--length MM] [--span MM] [--load N] [--offset MM] [--gravity] [--json]\n\n"
              "cantilever   clamps a --length MM section horizontally (free end --offset MM from the\n"
              "             distal tip, default 0), hangs --load N at the free end, solves the static\n"
              "             equilibrium; reports tip deflection (vertical) and slope.\n"
              "three-point  supports a --span MM section (default --length) at both ends, --load N at\n"
              "             midspan; reports the midspan deflection and the EI it implies (P S^3 / 48 d).\n"
              "buckling     critical axial load of the clamped-free --length MM section (eigen-analysis\n"
              "             of the discrete tangent stiffness) next to Euler's pi^2 EI / (4 L^2).\n"
              "No gravity, blood or walls unless --gravity. Defaults: --length 50 --load 0.01.\n"
              "--json prints one JSON object (device, test, length_mm, offset_mm, load_N, ei_N_mm2,\n"
              "ei_min_N_mm2 / ei_max_N_mm2 when not uniform, tip_deflection_mm, tip_slope_deg, nodes...).\n"
              "Exit: 0 solved, 1 unknown device or a solve that diverged or did not converge (the residual\n"
              "is named; nothing is printed on stdout), 2 bad arguments.\n",
              BenchRun};

}  // namespace app
