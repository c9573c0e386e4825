#pragma once
// A library call on untrusted input, run in a child process: a crash inside the library (gmsh
// 4.8 segfaults on some .msh files) becomes an error with the signal's name instead of taking
// the run down with no message.
#include <functional>
#include <string>

namespace rbc::flow {

// Runs `fn` in a forked child and returns the bytes it returns. An exception thrown by `fn` is
// rethrown here as std::runtime_error with its what(); a child killed by a signal, or one that
// exits without an answer, throws std::runtime_error "<what> crashed (SIGSEGV, signal 11)" or
// "<what> stopped without an answer (exit status N)".
// `fn` must not enter an OpenMP parallel region of more than one thread (libgomp's thread pool
// does not survive fork) and must not depend on other threads of the parent.
std::string call_isolated(const std::string& what, const std::function<std::string()>& fn);

}  // namespace rbc::flow
