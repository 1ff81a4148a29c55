"""The run side: compiling policies and plans into behaviour trees, the runner, teaching
sessions, dumps and the ``cobot`` command line."""
