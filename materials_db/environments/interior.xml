<?xml version="1.0" encoding="UTF-8"?>
<environment id="interior" name="Interior" file="hdri/interior.exr" intensity="1" tags="day indoor"/>
