# Sourced by the scripts: OpenMPI refuses to run as root unless told it may (CI runs as root), and more
# than two ranks on this two-core machine need oversubscription.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
