/* The MPI layer of aeroserv flutter (see flutter_mpi.h): MPI only when AEROSERV_HAVE_MPI. */
#include "flutter_mpi.h"

#include <stdio.h>
#include <stdlib.h>

#if defined(AEROSERV_HAVE_MPI)
#include <limits.h>
#include <mpi.h>
#include <time.h>

static int started;

int fmpi_built(void)
{
    return 1;
}

int fmpi_start(int *rank, int *size)
{
    *rank = 0;
    *size = 1;
    if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMI_SIZE") && !getenv("PMIX_RANK")) return 0;
    int init = 0;
    MPI_Initialized(&init);
    if (!init) {
        MPI_Init(NULL, NULL);
        started = 1;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
    return 0;
}

void fmpi_stop(void)
{
    if (started) MPI_Finalize();
    started = 0;
}

void fmpi_abort(int code)
{
    if (started) MPI_Abort(MPI_COMM_WORLD, code);
    exit(code);
}

void fmpi_bcast_int(int *v)
{
    if (started) MPI_Bcast(v, 1, MPI_INT, 0, MPI_COMM_WORLD);
}

void fmpi_send(int dest, int tag, const void *buf, size_t len)
{
    /* messages are a few kB: far below INT_MAX */
    MPI_Send(buf, len > INT_MAX ? INT_MAX : (int)len, MPI_BYTE, dest, tag, MPI_COMM_WORLD);
}

int fmpi_recv(int blocking, int *src, int *tag, void **buf, size_t *len)
{
    MPI_Status s;
    for (;;) {
        int flag = 0;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &s);
        if (flag) break;
        if (!blocking) return 0;
        /* a waiting rank sleeps (MPI_Probe would spin and take a core from the others) */
        struct timespec ts = {0, 2000000};
        nanosleep(&ts, NULL);
    }
    int n = 0;
    MPI_Get_count(&s, MPI_BYTE, &n);
    void *p = n > 0 ? malloc((size_t)n) : NULL;
    if (n > 0 && !p) return -1;
    MPI_Recv(p, n, MPI_BYTE, s.MPI_SOURCE, s.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    *src = s.MPI_SOURCE;
    *tag = s.MPI_TAG;
    *buf = p;
    *len = (size_t)n;
    return 1;
}

#else /* without MPI: one process */

int fmpi_built(void)
{
    return 0;
}

/* A launch by mpirun of a program without MPI: each process would do the whole sweep into
 * the same files, so it is refused (rank 0 of the starter's environment reports it). */
int fmpi_start(int *rank, int *size)
{
    *rank = 0;
    *size = 1;
    const char *n = getenv("OMPI_COMM_WORLD_SIZE");
    if (!n) n = getenv("PMI_SIZE");
    if (n && atoi(n) > 1) {
        const char *r = getenv("OMPI_COMM_WORLD_RANK");
        if (!r) r = getenv("PMI_RANK");
        if (!r || atoi(r) == 0)
            fprintf(stderr, "aeroserv: started as %s processes but built without MPI "
                            "(-DAEROSERV_WITH_MPI=ON with libopenmpi-dev): run one process (flutter: or --shard i/n)\n", n);
        return -1;
    }
    return 0;
}

void fmpi_stop(void)
{
}

void fmpi_abort(int code)
{
    exit(code);
}

void fmpi_bcast_int(int *v)
{
    (void)v;
}

void fmpi_send(int dest, int tag, const void *buf, size_t len)
{
    (void)dest;
    (void)tag;
    (void)buf;
    (void)len;
}

int fmpi_recv(int blocking, int *src, int *tag, void **buf, size_t *len)
{
    (void)blocking;
    *src = *tag = 0;
    *buf = NULL;
    *len = 0;
    return 0;
}

#endif
