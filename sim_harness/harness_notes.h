/* harness_notes.h: the report's notes (harness_notes.c), one sentence each, collected by the
 * set-up, the real-time setting and main and written by the report (harness_report.c). */
#ifndef HARNESS_NOTES_H
#define HARNESS_NOTES_H

#define HS_MAX_NOTES 16

/* notes[n++] = FMT with A and B, at most HS_MAX_NOTES (outside the run: it allocates). */
void hs_add_note(char* notes[], int* n, const char* fmt, const char* a, const char* b);

#endif /* HARNESS_NOTES_H */
