#include "subprocess.hpp"

#include "sph/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

#ifndef SPH_PYTHON_EXECUTABLE
#define SPH_PYTHON_EXECUTABLE "python3"
#endif
#ifndef SPH_PYTHON_DIR
#define SPH_PYTHON_DIR ""
#endif

namespace sph::app {

pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& log,
            const std::vector<std::string>& env) {
    std::vector<char*> argv;
    for (const auto& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::vector<std::string> envs;
    for (char** e = environ; *e; ++e) {
        const std::string entry(*e);
        bool replaced = false;
        for (const auto& add : env)
            replaced |= entry.substr(0, entry.find('=') + 1) == add.substr(0, add.find('=') + 1);
        if (!replaced)
            envs.push_back(entry);
    }
    envs.insert(envs.end(), env.begin(), env.end());
    std::vector<char*> envp;
    for (auto& e : envs)
        envp.push_back(e.data());
    envp.push_back(nullptr);

    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    if (!log.empty()) {
        posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(),
                                         O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
    }
    pid_t pid = 0;
    const int rc = args[0].find('/') == std::string::npos
                       ? posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), envp.data())
                       : posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        throw IoError("cannot start " + args[0] + ": " + std::strerror(rc));
    return pid;
}

pid_t waitAny(int& exit_code) {
    int status = 0;
    pid_t pid;
    do
        pid = waitpid(-1, &status, 0);
    while (pid < 0 && errno == EINTR);
    if (pid < 0)
        throw IoError(std::string("waitpid: ") + std::strerror(errno));
    exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return pid;
}

int runProcess(const std::vector<std::string>& args, const std::filesystem::path& log,
               const std::vector<std::string>& env) {
    const pid_t pid = spawn(args, log, env);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            throw IoError(std::string("waitpid: ") + std::strerror(errno));
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::filesystem::path selfExecutable() {
    std::error_code ec;
    auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec)
        throw IoError("cannot find the sphmovie binary (/proc/self/exe): " + ec.message());
    return p;
}

PythonCommand pythonCommand() {
    PythonCommand c;
    const char* over = std::getenv("SPHMOVIE_PYTHON");
    c.interpreter = over && *over ? over : SPH_PYTHON_EXECUTABLE;
    std::string path = SPH_PYTHON_DIR;
    if (const char* old = std::getenv("PYTHONPATH"); old && *old)
        path += std::string(":") + old;
    c.env = {"PYTHONPATH=" + path, "MPLBACKEND=Agg"};
    return c;
}

bool runPlot(const std::vector<std::string>& args) {
    const PythonCommand py = pythonCommand();
    if (py.interpreter.empty()) {
        std::fprintf(stderr, "sphmovie: warning: no Python with numpy and matplotlib was found "
                             "when sphmovie was configured; run scripts/setup.sh (or set "
                             "SPHMOVIE_PYTHON) to get the plots\n");
        return false;
    }
    std::vector<std::string> cmd = {py.interpreter, "-m", "sphmovie.plot"};
    cmd.insert(cmd.end(), args.begin(), args.end());
    int rc = 0;
    try {
        rc = runProcess(cmd, {}, py.env);
    } catch (const IoError& e) {
        std::fprintf(stderr, "sphmovie: warning: %s; no plot made\n", e.what());
        return false;
    }
    if (rc != 0) {
        std::fprintf(stderr,
                     "sphmovie: warning: the plot script failed (%s -m sphmovie.plot, exit %d); "
                     "the tables are written\n",
                     py.interpreter.c_str(), rc);
        return false;
    }
    return true;
}

} // namespace sph::app
