# Firmware example: tick-loop odometry for the mecanum robot on the generated header.
#   make host       build and run the host demo
#   make cortex-m   compile odometry.c for a Cortex-M4F (hard float) and print its size
GENERATED ?= ../../generated/mecanum
CC ?= gcc
ARM_CC ?= arm-none-eabi-gcc
WARN := -std=c99 -Wall -Wextra -Werror -pedantic -Wshadow -Wconversion -Wdouble-promotion
DEFS := -DMECANUM_REAL=float -I$(GENERATED)
BUILD ?= build

.PHONY: host cortex-m clean

host: $(BUILD)/odometry_host
	$(BUILD)/odometry_host

$(BUILD)/odometry_host: odometry.c main_host.c odometry.h $(GENERATED)/mecanum.h
	mkdir -p $(BUILD)
	$(CC) $(WARN) $(DEFS) -O2 odometry.c main_host.c -o $@ -lm

cortex-m: odometry.c odometry.h $(GENERATED)/mecanum.h
	mkdir -p $(BUILD)
	$(ARM_CC) $(WARN) $(DEFS) -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard \
		-Os -ffunction-sections -c odometry.c -o $(BUILD)/odometry_m4.o
	arm-none-eabi-size $(BUILD)/odometry_m4.o

clean:
	rm -rf $(BUILD)
