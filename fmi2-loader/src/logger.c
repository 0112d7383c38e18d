/*
 * The FMI 2.0 logger of fmi2-loader, the importer (fmi2CallbackLogger, FMI 2.0.4 section 2.1.5).
 *
 * fmi2CallbackLogger is a C variadic function: `message` is a printf format and the
 * arguments follow it. Stable Rust cannot define a variadic function, so the logger is
 * written here in C and does what real importers do: it formats the message with va_list
 * and vsnprintf, then hands the result to the Rust sink `fmi2_loader_log_sink`, which appends
 * it to the record that `componentEnvironment` points to.
 *
 * Built by build.rs with the `cc` crate (mingw-w64 for x86_64-pc-windows-gnu, with
 * __USE_MINGW_ANSI_STDIO=1 so that vsnprintf is the C99 one).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

/* Defined in Rust (src/call.rs). `status` is an fmi2Status. */
extern void fmi2_loader_log_sink(void *component_environment, const char *instance_name,
                                 unsigned int status, const char *category,
                                 const char *message);

/* The largest formatted message accepted; longer ones are truncated to it. */
#define FMI2_LOADER_MAX_MESSAGE (1u << 20)

void fmi2_loader_logger(void *component_environment, const char *instance_name,
                        unsigned int status, const char *category, const char *message, ...)
{
    char small[512];
    char *text = small;
    size_t size = sizeof small;
    char *heap = NULL;
    va_list args;

    if (message == NULL) {
        fmi2_loader_log_sink(component_environment, instance_name, status, category, NULL);
        return;
    }
    for (;;) {
        int n;
        va_start(args, message);
        n = vsnprintf(text, size, message, args);
        va_end(args);
        if (n >= 0 && (size_t)n < size) {
            break; /* complete */
        }
        if (size >= FMI2_LOADER_MAX_MESSAGE) {
            break; /* truncated, still NUL-terminated by vsnprintf */
        }
        /* C99 returns the length needed; an old-style vsnprintf returns -1: double. */
        size = (n >= 0) ? (size_t)n + 1 : size * 2;
        if (size > FMI2_LOADER_MAX_MESSAGE) {
            size = FMI2_LOADER_MAX_MESSAGE;
        }
        free(heap);
        heap = malloc(size);
        if (heap == NULL) {
            text = small;
            size = sizeof small;
            va_start(args, message);
            (void)vsnprintf(text, size, message, args);
            va_end(args);
            break;
        }
        text = heap;
    }
    text[size - 1] = '\0';
    fmi2_loader_log_sink(component_environment, instance_name, status, category, text);
    free(heap);
}
