"""What every layer uses: the checks of every value given (:mod:`.checks`), the one way files are
read and written (:mod:`.files`) and the process-wide caches (:mod:`.memo`). Imports only
:mod:`absprob.errors`."""
