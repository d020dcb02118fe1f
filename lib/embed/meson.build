# lib/embed
