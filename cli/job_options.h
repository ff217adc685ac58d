#pragma once
// A job kind's option table turned into a CLI11 subcommand's options: every entry becomes
// --name (or a positional), the raw text is kept as typed, and after parsing each given
// value goes through the table's own set(), so the command line validates exactly as a
// batch manifest does.
#include "cli/commands.h"
#include "cli/terminal_observer.h"
#include "jobs/job_key.h"
#include "jobs/options.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

namespace relief::cli {

template <class Job>
class JobOptionBinding {
public:
    JobOptionBinding(CLI::App* cmd, const jobs::OptionTable<Job>& table) : m_table(table) {
        const Job defaults{};
        for (const auto& o : table) {
            std::string help = o.help;
            const std::string def = o.get(defaults);
            if (!def.empty() && o.type != jobs::OptionType::Flag && help.find("default") == std::string::npos)
                help += " (default " + def + ")";
            const bool listed_in_type = o.type == jobs::OptionType::Choice && o.allowed.size() <= 4;
            if (!o.allowed.empty() && !listed_in_type && help.find(o.allowed.back()) == std::string::npos) {
                help += o.type == jobs::OptionType::List ? "; any of: " : "; one of: ";
                help += jobs::join_words(o.allowed);
            }
            std::string names = o.positional ? o.name : "--" + o.name;
            if (!o.alias.empty()) names = o.alias + "," + names;
            // (add_option(name, std::string) would take the string as the variable to fill)
            CLI::Option* opt = nullptr;
            if (o.type == jobs::OptionType::Flag) {
                opt = cmd->add_flag(names);
            } else {
                opt = cmd->add_option(names)->expected(1)->type_name(type_name(o));
                if (o.repeatable) opt->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
                else opt->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
            }
            opt->description(help);
            m_cli.push_back(opt);
        }
    }

    /// Sets every option given on the command line on `job` (which holds the defaults).
    /// Throws relief::Error (Usage) naming the option on a bad value.
    void apply(Job& job) const {
        for (std::size_t i = 0; i < m_table.size(); ++i) {
            const auto& o = m_table[i];
            const CLI::Option* opt = m_cli[i];
            if (opt->count() == 0) continue;
            if (o.type == jobs::OptionType::Flag) {
                o.set(job, "true");
                continue;
            }
            for (const std::string& v : opt->results()) o.set(job, v);
        }
    }

    /// Whether `name` was given on the command line.
    bool given(const std::string& name) const {
        for (std::size_t i = 0; i < m_table.size(); ++i)
            if (m_table[i].name == name) return m_cli[i]->count() > 0;
        return false;
    }

private:
    static std::string type_name(const jobs::Option<Job>& o) {
        switch (o.type) {
            case jobs::OptionType::Integer: return "INT";
            case jobs::OptionType::Number: return "NUMBER";
            case jobs::OptionType::Path: return "PATH";
            case jobs::OptionType::Choice: return o.allowed.size() <= 4 ? jobs::join_words(o.allowed, "|") : "NAME";
            case jobs::OptionType::List: return "LIST";
            default: return "TEXT";
        }
    }

    const jobs::OptionTable<Job>& m_table;
    std::vector<CLI::Option*> m_cli;
};

/// The job the command line describes, run with a terminal observer (progress bar labelled
/// `label`, info and warnings on stderr); its summary is printed and its result returned.
/// `run(job, ctx)` runs it (jobs::run, or a kind's variant of it).
template <class Job, class Run>
jobs::JobResult run_job_from_command_line(const GlobalOptions& g, const JobOptionBinding<Job>& options,
                                          const char* label, Run run) {
    Job job;
    options.apply(job);
    jobs::validate(job);
    TerminalObserver observer(g, label);
    jobs::JobContext ctx;
    ctx.observer = &observer;
    ctx.threads = g.threads;
    ctx.stop = g.stop;
    ctx.job_key = jobs::job_key(job);
    jobs::JobResult r = run(job, ctx);
    observer.finish();
    log_info(g, r.summary);
    return r;
}

template <class Job>
std::shared_ptr<JobOptionBinding<Job>> bind_job_options(CLI::App* cmd, const jobs::OptionTable<Job>& table) {
    return std::make_shared<JobOptionBinding<Job>>(cmd, table);
}

}  // namespace relief::cli
