// panservo params: the parameter table, as text or as docs/scenes.md's Markdown tables.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "files.hpp"
#include "panservo/scene/docs.hpp"
#include "panservo/scene/section.hpp"

namespace panservo {

namespace {

int run_params(bool markdown, const std::string& check, const std::string& update) {
  if (!check.empty()) {
    const auto problems = check_params_doc(read_text_file(check));
    for (const std::string& p : problems)
      std::fprintf(stderr, "%s: %s\n", check.c_str(), p.c_str());
    return problems.empty() ? kExitOk : kExitRuntime;
  }
  if (!update.empty()) {
    const std::string page = update_params_doc(read_text_file(update));
    write_text_file(update, page);
    return kExitOk;
  }
  for (const auto& s : sections()) {
    if (markdown) {
      std::printf("### %s (section %s)\n\n%s\n", std::string(s->title()).c_str(),
                  std::string(s->name()).c_str(), params_markdown(s->name(), {}).c_str());
      continue;
    }
    std::printf("[%s] %s\n", std::string(s->name()).c_str(), std::string(s->title()).c_str());
    for (const ParamInfo* p : s->params()) {
      std::printf("  %-30s %s%s\n", std::string(p->key).c_str(), std::string(p->help).c_str(),
                  p->live() ? " (live)" : "");
    }
  }
  return kExitOk;
}

const Subcommand params_command(
    "params", "List every scene parameter (the parameter table): key, range, default, meaning",
    [](CLI::App& sub) {
      auto markdown = std::make_shared<bool>(false);
      auto check = std::make_shared<std::string>();
      auto update = std::make_shared<std::string>();
      sub.add_flag("--markdown", *markdown, "Markdown tables, as in docs/scenes.md");
      auto* c = sub.add_option("--check-doc", *check,
                               "Check a page's generated tables (<!-- params ... -->) against "
                               "the table; exit 1 when they differ")
                    ->type_name("FILE.md");
      sub.add_option("--update-doc", *update, "Regenerate a page's tables in place")
          ->type_name("FILE.md")
          ->excludes(c);
      return [=] { return run_params(*markdown, *check, *update); };
    });

}  // namespace

}  // namespace panservo
