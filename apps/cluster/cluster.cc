#include "cluster/cluster.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

#ifdef DERRICK_HAVE_MPI
#include <dlfcn.h>
#include <mpi.h>
#endif

namespace derrick::cluster {
namespace {

int g_rank = 0, g_size = 1;
bool g_initialised = false;

#ifdef DERRICK_HAVE_MPI
// Ipopt's sequential MUMPS (libmumps_common_seq, libdmumps_seq) defines a fake MPI_Init,
// MPI_Comm_rank and MPI_Finalize of its own, and it comes before libmpi in the process's symbol
// order: a plain call to MPI_Comm_rank got MUMPS's, which says rank 0 on every rank. derrick
// therefore calls MPI through libmpi's own definitions, looked up in libmpi itself; MUMPS keeps
// its stubs, which is what its sequential build expects.
struct MpiApi {
  int (*init_thread)(int*, char***, int, int*);
  int (*comm_rank)(MPI_Comm, int*);
  int (*comm_size)(MPI_Comm, int*);
  int (*send)(const void*, int, MPI_Datatype, int, int, MPI_Comm);
  int (*probe)(int, int, MPI_Comm, MPI_Status*);
  int (*iprobe)(int, int, MPI_Comm, int*, MPI_Status*);
  int (*get_count)(const MPI_Status*, MPI_Datatype, int*);
  int (*recv)(void*, int, MPI_Datatype, int, int, MPI_Comm, MPI_Status*);
  int (*abort)(MPI_Comm, int);
  int (*finalize)();
};

template <typename F>
void Bind(void* library, const char* name, F& f) {
  f = reinterpret_cast<F>(dlsym(library, name));
  if (!f) throw std::runtime_error(std::string("MPI: libmpi has no ") + name);
}

MpiApi LoadMpi() {
#ifndef OPEN_MPI
  // Another MPI (MPICH, ...): called as linked; the MUMPS clash above is OpenMPI's symbol order.
  return MpiApi{&MPI_Init_thread, &MPI_Comm_rank, &MPI_Comm_size, &MPI_Send, &MPI_Probe, &MPI_Iprobe,
                &MPI_Get_count, &MPI_Recv, &MPI_Abort, &MPI_Finalize};
#else
  // libmpi is linked in: find the file that defines MPI_COMM_WORLD (MUMPS does not) and look the
  // functions up there, not in the process's global scope.
  Dl_info info;
  if (!dladdr(reinterpret_cast<void*>(&ompi_mpi_comm_world), &info) || !info.dli_fname) {
    throw std::runtime_error("MPI: cannot locate libmpi");
  }
  void* library = dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD);
  // The executable holds a copy of MPI_COMM_WORLD (a copy relocation): then dladdr names the
  // executable, and libmpi is found by its soname instead.
  if (!library || dlsym(library, "MPI_Comm_size") == nullptr) library = dlopen("libmpi.so.40", RTLD_NOW | RTLD_NOLOAD);
  if (!library) throw std::runtime_error("MPI: libmpi is not loaded");
  MpiApi api{};
  Bind(library, "MPI_Init_thread", api.init_thread);
  Bind(library, "MPI_Comm_rank", api.comm_rank);
  Bind(library, "MPI_Comm_size", api.comm_size);
  Bind(library, "MPI_Send", api.send);
  Bind(library, "MPI_Probe", api.probe);
  Bind(library, "MPI_Iprobe", api.iprobe);
  Bind(library, "MPI_Get_count", api.get_count);
  Bind(library, "MPI_Recv", api.recv);
  Bind(library, "MPI_Abort", api.abort);
  Bind(library, "MPI_Finalize", api.finalize);
  return api;
#endif
}

MpiApi g_mpi{};

// A launcher (OpenMPI's mpirun, Slurm's srun through PMI/PMIx) sets one of these; a plain
// `derrick` run sets none, and then MPI is not touched (no singleton start-up, no warnings).
bool UnderLauncher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}
#endif

}  // namespace

Session::Session(int& argc, char**& argv) {
#ifdef DERRICK_HAVE_MPI
  if (!UnderLauncher()) return;
  g_mpi = LoadMpi();
  int provided = 0;
  // Only the main thread talks to MPI; the worker threads of a case never do.
  g_mpi.init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_mpi.comm_rank(MPI_COMM_WORLD, &g_rank);
  g_mpi.comm_size(MPI_COMM_WORLD, &g_size);
  g_initialised = true;
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
#ifdef DERRICK_HAVE_MPI
  if (g_initialised) g_mpi.finalize();
#endif
}

int Rank() { return g_rank; }
int Size() { return g_size; }

bool Available() {
#ifdef DERRICK_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void Send(int destination, int tag, const std::string& text) {
#ifdef DERRICK_HAVE_MPI
  if (!g_initialised) throw std::logic_error("cluster::Send without an MPI launch");
  g_mpi.send(text.data(), static_cast<int>(text.size()), MPI_CHAR, destination, tag, MPI_COMM_WORLD);
#else
  (void)destination, (void)tag, (void)text;
  throw std::logic_error("cluster::Send: derrick was built without MPI");
#endif
}

#ifdef DERRICK_HAVE_MPI
namespace {
Message ReceiveProbed(MPI_Status& status) {
  int count = 0;
  g_mpi.get_count(&status, MPI_CHAR, &count);
  Message m;
  m.source = status.MPI_SOURCE;
  m.tag = status.MPI_TAG;
  m.text.resize(static_cast<size_t>(count));
  g_mpi.recv(m.text.data(), count, MPI_CHAR, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return m;
}
}  // namespace
#endif

Message Receive() {
#ifdef DERRICK_HAVE_MPI
  if (!g_initialised) throw std::logic_error("cluster::Receive without an MPI launch");
  MPI_Status status;
  g_mpi.probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
  return ReceiveProbed(status);
#else
  throw std::logic_error("cluster::Receive: derrick was built without MPI");
#endif
}

std::optional<Message> TryReceive() {
#ifdef DERRICK_HAVE_MPI
  if (!g_initialised) throw std::logic_error("cluster::TryReceive without an MPI launch");
  MPI_Status status;
  int waiting = 0;
  g_mpi.iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &waiting, &status);
  if (!waiting) return std::nullopt;
  return ReceiveProbed(status);
#else
  throw std::logic_error("cluster::TryReceive: derrick was built without MPI");
#endif
}

void Abort(int code) {
#ifdef DERRICK_HAVE_MPI
  if (g_initialised) g_mpi.abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace derrick::cluster
