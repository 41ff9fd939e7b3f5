/* cli.h — sub-commands of the `dilato` program; main.c dispatches on argv[1].
 * Each returns the process exit status (documented in `dilato --help`). */
#ifndef DILATO_CLI_H
#define DILATO_CLI_H

/* Exit statuses shared by every sub-command. */
enum {
  DL_EXIT_OK = 0,          /* finished                                            */
  DL_EXIT_FAIL = 1,        /* error: message on stderr                            */
  DL_EXIT_USAGE = 2,       /* bad command line                                    */
  DL_EXIT_UNSTABLE = 3,    /* run stopped: NaN / overlap / escape; post-mortem kept */
  DL_EXIT_DIFFERENT = 4,   /* `diff`: states differ                               */
  DL_EXIT_BUSY = 5,        /* run/resume: another process writes the run folder;
                              nothing was touched (do not requeue blindly)        */
  DL_EXIT_NOSPACE = 6,     /* run/resume: no space left on the disk; the last good
                              checkpoint and the series are kept (rerun where
                              there is room: it resumes from them)                */
  DL_EXIT_SIGNALLED = 75   /* stopped by SIGTERM/SIGINT/SIGUSR1 after a checkpoint
                              (EX_TEMPFAIL: requeue and rerun the same command)   */
};

int dl_cli_run(int argc, char **argv);     /* run.c         */
int dl_cli_resume(int argc, char **argv);  /* run.c         */
int dl_cli_inspect(int argc, char **argv); /* cmd_restart.c */
int dl_cli_diff(int argc, char **argv);    /* cmd_restart.c */
int dl_cli_check(int argc, char **argv);   /* main.c: validate scene files only */
int dl_cli_sweep(int argc, char **argv);   /* cmd_sweep.c: parameter sweeps      */
int dl_cli_status(int argc, char **argv);  /* cmd_status.c: a run's progress    */
int dl_cli_export(int argc, char **argv);  /* cmd_export.c: LAMMPS dump / XYZ   */
int dl_cli_mobilisation(int argc, char **argv); /* cmd_mobilisation.c: friction mobilised per height */
int dl_cli_movie(int argc, char **argv);   /* cmd_movie.c: PNG frames, MP4/GIF movies */

#endif
