"""The application: the ``gyroctl`` command line, its output folders and report writers.

The library (everything else in :mod:`gyroctl`) never imports this package: it
computes and returns python-control objects and plain data, usable from Python; this
package reads the command line, writes the files (:mod:`gyroctl.app.folders`,
:mod:`gyroctl.app.formats`, :mod:`gyroctl.app.reports`) and maps errors to exit
codes (:mod:`gyroctl.app.cli`).
"""
