# tests/synth
