// The scene reader under fuzzing (label regression): 2,000 mutations of the shipped scenes
// (cases/*/*.prm), drawn with a fixed seed: a value replaced by nan, inf, -1, 0, 1e308, nothing,
// a word, a list one item short or one too long; a line deleted or doubled; a few bytes changed.
// Each mutated scene is read and run in-process for two steps ('Time/Max steps = 2', no
// pictures, at most 2e5 lattice points), and must end as the command line would with
//   exit 0: a valid scene (here: it runs its two steps and stops at 'Time/Max steps');
//   exit 2: base::InputError, one line "FILE:LINE: ENTRY: reason" naming the mutated file,
//           and no summary.json;
//   exit 3: run::InstabilityError, the guard (a NaN, an inverted element...), no summary.json;
// never with any other exception (exit 1), a signal or a hang (ctest's timeout). A sample of the
// mutations also goes through the binary itself, whose exit status must agree.
#include <app/run_scene.h>
#include <app/scene_parameters.h>
#include <tests/run_sphfem.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{
  /// The number of mutations (the scenes in turn) and every how many one runs the binary too.
  constexpr unsigned int n_default_mutations = 2000;
  constexpr unsigned int binary_every        = 200;
  constexpr double       max_points       = 2e5;
  const std::vector<std::string> settings = {"Time/Max steps=2", "Output/Picture times=",
                                             "Output/Write snapshots=false"};

  std::vector<std::string> lines_of(const std::string &text)
  {
    std::vector<std::string> lines;
    std::istringstream       in(text);
    for (std::string line; std::getline(in, line);)
      lines.push_back(line);
    return lines;
  }

  std::string joined(const std::vector<std::string> &lines)
  {
    std::string text;
    for (const auto &l : lines)
      text += l + "\n";
    return text;
  }

  /// One mutation of `text` and what it did, for the failure messages.
  std::pair<std::string, std::string> mutate(const std::string &text, std::mt19937_64 &random)
  {
    std::vector<std::string> lines = lines_of(text);
    std::vector<std::size_t> sets;
    for (std::size_t k = 0; k < lines.size(); ++k)
      {
        const auto first = lines[k].find_first_not_of(" \t");
        if (first != std::string::npos && lines[k].compare(first, 4, "set ") == 0 &&
            lines[k].find('=') != std::string::npos)
          sets.push_back(k);
      }
    auto pick = [&](const std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(random); };
    const unsigned int kind = static_cast<unsigned int>(pick(11));
    if (kind <= 7 && !sets.empty())
      {
        const std::size_t k     = sets[pick(sets.size())];
        std::string &     line  = lines[k];
        const auto        equal = line.find('=');
        std::string       value = line.substr(equal + 1);
        value                   = value.substr(0, value.find('#'));
        const auto b = value.find_first_not_of(" \t"), e = value.find_last_not_of(" \t");
        value = b == std::string::npos ? "" : value.substr(b, e - b + 1);
        static const char *replacements[] = {"nan", "inf", "-1", "0", "1e308", "", "banana"};
        std::string        replaced;
        if (kind < 7)
          replaced = replacements[kind];
        else if (value.find(',') != std::string::npos)
          replaced = value.substr(0, value.rfind(',')); // one item short
        else
          replaced = value + ", 1"; // one too many
        const std::string what = "line " + std::to_string(k + 1) + ": '" + value + "' -> '" + replaced + "'";
        line = line.substr(0, equal + 1) + " " + replaced;
        return {joined(lines), what};
      }
    if (kind == 8 || (kind <= 7 && sets.empty()))
      {
        const std::size_t k = pick(lines.size());
        const std::string what = "line " + std::to_string(k + 1) + " deleted: " + lines[k];
        lines.erase(lines.begin() + k);
        return {joined(lines), what};
      }
    if (kind == 9)
      {
        const std::size_t k = pick(lines.size());
        const std::string what = "line " + std::to_string(k + 1) + " doubled: " + lines[k];
        lines.insert(lines.begin() + k, lines[k]);
        return {joined(lines), what};
      }
    // A few bytes changed, to characters that matter to the reader.
    static const std::string alphabet = "=,;#.-+e0123456789 \nabcxyzABC/()";
    std::string              out      = text;
    std::string              what     = "bytes changed at";
    const std::size_t        n        = 1 + pick(3);
    for (std::size_t m = 0; m < n; ++m)
      {
        const std::size_t at = pick(out.size());
        out[at]              = alphabet[pick(alphabet.size())];
        what += " " + std::to_string(at);
      }
    return {out, what};
  }

  /// How the command line would end: 0, 2, 3, or 1 with the message of anything else.
  std::pair<int, std::string> run_in_process(const std::string &file, const fs::path &output)
  {
    try
      {
        const auto scene = sphfem::app::SceneParameters::read(file, settings, max_points);
        sphfem::app::RunOptions options;
        options.quiet            = true;
        options.output_directory = output.string();
        sphfem::app::run_scene(scene, options);
        return {0, ""};
      }
    catch (const sphfem::base::InputError &e)
      {
        return {2, e.what()};
      }
    catch (const sphfem::run::InstabilityError &e)
      {
        const std::string what = e.what();
        return {what.find("'Time/Max steps' reached") != std::string::npos ? 0 : 3, what};
      }
    catch (const std::exception &e)
      {
        return {1, e.what()};
      }
  }
} // namespace

TEST(Fuzz, MutatedScenesEndWithExitStatus0Or2Or3)
{
  std::vector<fs::path> scenes;
  for (const auto &folder : fs::directory_iterator(fs::path(SPHFEM_SOURCE_DIR) / "cases"))
    for (const auto &file : fs::directory_iterator(folder.path()))
      if (file.path().extension() == ".prm")
        scenes.push_back(file.path());
  std::sort(scenes.begin(), scenes.end());
  ASSERT_GE(scenes.size(), 20u);

  // CI draws the fixed sequence; SPHFEM_FUZZ_SEED / SPHFEM_FUZZ_COUNT explore others by hand.
  const char *     seed_text  = std::getenv("SPHFEM_FUZZ_SEED");
  const char *     count_text = std::getenv("SPHFEM_FUZZ_COUNT");
  const unsigned long long seed = seed_text ? std::stoull(seed_text) : 20261217ull;
  const unsigned int n_mutations = count_text ? std::stoul(count_text) : n_default_mutations;
  std::mt19937_64  random(seed);
  const fs::path   work = fs::path(testing::TempDir()) / "sphfem_fuzz";
  unsigned int     count[4] = {0, 0, 0, 0};
  const auto       start    = std::chrono::steady_clock::now();
  for (unsigned int n = 0; n < n_mutations; ++n)
    {
      const fs::path &original = scenes[n % scenes.size()];
      std::ifstream   in(original);
      std::stringstream text;
      text << in.rdbuf();
      const auto [mutated, what] = mutate(text.str(), random);
      // The scene keeps its folder's and file's names (its scene name), in a folder of its own.
      const fs::path dir = work / original.parent_path().filename();
      fs::create_directories(dir);
      const fs::path file = dir / original.filename();
      std::ofstream(file) << mutated;
      const fs::path output = work / "out";
      fs::remove_all(output);
      const std::string label = "mutation " + std::to_string(n) + " of " + original.string() + " (" + what + ")";

      // Named before it runs: a crash leaves its name as the last line of the test's output.
      std::cout << label << std::endl;
      const auto [status, message] = run_in_process(file.string(), output);
      EXPECT_NE(status, 1) << label << ": exit 1: " << message;
      ++count[std::min(status, 3)];
      if (status == 2)
        {
          EXPECT_TRUE(std::regex_match(message, std::regex("^" + file.string() + ":[0-9]+: [^\n]+: [^\n]+$")))
            << label << ": not one line FILE:LINE: ENTRY: reason: " << message;
        }
      if (status != 0)
        {
          EXPECT_FALSE(fs::exists(output / "summary.json")) << label;
        }
      if (n % binary_every == 0)
        {
          // The binary itself: the same exit status (0 here: stopped at Max steps, exit 3).
          std::string arguments = file.string() + " --quiet --max-particles 200000 --output " + output.string();
          for (const auto &s : settings)
            arguments += " --set '" + s + "'";
          fs::remove_all(output);
          const auto r = sphfem::testing_support::run_sphfem(arguments);
          const bool max_steps = r.output.find("'Time/Max steps' reached") != std::string::npos;
          EXPECT_EQ(r.status == 3 && max_steps ? 0 : r.status, status) << label << ": " << r.output;
        }
    }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << n_mutations << " mutations in " << wall << " s: " << count[0] << " valid, " << count[2]
            << " refused (exit 2), " << count[3] << " stopped by the guard (exit 3)" << std::endl;
  // The mutations reach both sides of the reader.
  EXPECT_GT(count[0], n_mutations / 20);
  EXPECT_GT(count[2], n_mutations / 4);
  fs::remove_all(work);
}
