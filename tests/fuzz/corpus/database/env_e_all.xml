<?xml version="1.0" encoding="UTF-8"?>
<environment id="e_all" file="hdri/e_all.hdr" tags="outdoor indoor"/>
