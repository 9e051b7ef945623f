<?xml version="1.0" encoding="UTF-8"?>
<environment id="e_test" file="hdri/e_test.hdr" tags="outdoor" pool="test"/>
