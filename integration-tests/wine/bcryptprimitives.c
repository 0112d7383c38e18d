/*
 * A minimal stand-in for Windows' bcryptprimitives.dll, for tests under Wine only.
 *
 * Rust's standard library on Windows imports ProcessPrng from bcryptprimitives.dll (the
 * system's random number generator, used e.g. to seed HashMap). Every Windows 10+ system
 * ships that DLL; Wine 8 (Debian 12) does not, so without it neither the win64 FMU DLLs nor
 * the test master load there. This stand-in exports the one function with the same contract
 *
 *     BOOL WINAPI ProcessPrng(PBYTE pbData, SIZE_T cbData)   -- fill pbData, always TRUE
 *
 * on top of BCryptGenRandom (bcrypt.dll, which Wine has). `cargo xtask test` compiles it
 * with MinGW-w64 into the system32 folder of the fresh Wine prefix it creates; it is never
 * shipped in an archive.
 */
#include <windows.h>
#include <bcrypt.h>

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len)
{
    while (len > 0) {
        ULONG chunk = len > 0x40000000 ? 0x40000000 : (ULONG)len;
        if (!BCRYPT_SUCCESS(BCryptGenRandom(NULL, data, chunk, BCRYPT_USE_SYSTEM_PREFERRED_RNG))) {
            /* Windows' ProcessPrng never fails; a failure here is a broken test setup. */
            ExitProcess(70);
        }
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
